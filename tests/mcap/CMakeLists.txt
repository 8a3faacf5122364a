v2v_add_gtest(mcap_test UNIT mcap_test.cc)
target_link_libraries(mcap_test PRIVATE v2v_mcap)

# Foxglove's reader (@mcap/core, npm, deploy/install.sh) on our files: needs node.
add_executable(mcap_js_test mcap_js_test.cc)
target_link_libraries(mcap_js_test PRIVATE GTest::gtest_main v2v_mcap nlohmann_json::nlohmann_json)
target_compile_definitions(mcap_js_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}" V2V_BINARY="$<TARGET_FILE:v2v>")
add_dependencies(mcap_js_test v2v)
v2v_target_warnings(mcap_js_test)
gtest_discover_tests(mcap_js_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300)
