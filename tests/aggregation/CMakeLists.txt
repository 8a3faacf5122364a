v2v_add_gtest(aggregation_test bev_warp_test.cc v2vnet_test.cc baselines_test.cc)
target_link_libraries(aggregation_test PRIVATE v2v_aggregation v2v_fusion_train)

add_executable(fusion_train_test fusion_train_test.cc)
target_link_libraries(fusion_train_test PRIVATE GTest::gtest_main v2v_fusion_train nlohmann_json::nlohmann_json)
target_compile_definitions(fusion_train_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}" V2V_BINARY="$<TARGET_FILE:v2v>")
add_dependencies(fusion_train_test v2v)
v2v_target_warnings(fusion_train_test)
gtest_discover_tests(fusion_train_test DISCOVERY_TIMEOUT 120 PROPERTIES LABELS integration TIMEOUT 900)

v2v_add_gtest(fusion_study_test fusion_study_test.cc train_stage_test.cc)
target_link_libraries(fusion_study_test PRIVATE v2v_fusion_study nlohmann_json::nlohmann_json)
