v2v_add_gtest(compression_test UNIT rans_coder_test.cc bitstream_container_test.cc feature_codec_battery_test.cc
  draco_lidar_codec_test.cc codec_bench_test.cc)
target_link_libraries(compression_test PRIVATE v2v_compression v2v_codec_bench)

# The learned codec (libtorch): its own binary so the torch-free suite stays light.
add_executable(learned_codec_test learned_codec_test.cc)
target_link_libraries(learned_codec_test PRIVATE GTest::gtest_main v2v_learned_codec v2v_train nlohmann_json::nlohmann_json)
# The cross-process determinism test's other process (a helper, not a test).
add_executable(learned_codec_decode_child learned_codec_decode_child.cc)
target_link_libraries(learned_codec_decode_child PRIVATE v2v_learned_codec)
v2v_target_warnings(learned_codec_decode_child)
add_dependencies(learned_codec_test learned_codec_decode_child)
target_compile_definitions(learned_codec_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  V2V_DECODE_CHILD="$<TARGET_FILE:learned_codec_decode_child>")
v2v_target_warnings(learned_codec_test)
gtest_discover_tests(learned_codec_test DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)

add_executable(checkerboard_context_test checkerboard_context_test.cc)
target_link_libraries(checkerboard_context_test PRIVATE GTest::gtest_main v2v_learned_codec)
v2v_target_warnings(checkerboard_context_test)
gtest_discover_tests(checkerboard_context_test DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
