v2v_add_gtest(vehicle_pipeline_test vehicle_pipeline_test.cc)
target_link_libraries(vehicle_pipeline_test PRIVATE v2v_vehicle)
target_compile_definitions(vehicle_pipeline_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Whole fleets of real vehicle processes (DDS, perception, codec, V2VNet).
add_executable(fleet_e2e_test fleet_e2e_test.cc)
target_link_libraries(fleet_e2e_test PRIVATE GTest::gtest_main v2v_runtime nlohmann_json::nlohmann_json)
target_include_directories(fleet_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fleet_e2e_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}" V2V_BINARY="$<TARGET_FILE:v2v>")
add_dependencies(fleet_e2e_test v2v)
v2v_target_warnings(fleet_e2e_test)
gtest_discover_tests(fleet_e2e_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL TRUE)

v2v_add_gtest(sweep_recording_test sweep_recording_test.cc)
target_link_libraries(sweep_recording_test PRIVATE v2v_vehicle)

v2v_add_gtest(vehicle_library_test node_spec_test.cc fleet_spec_test.cc stress_sweep_test.cc experiment_config_test.cc)
target_link_libraries(vehicle_library_test PRIVATE v2v_vehicle nlohmann_json::nlohmann_json)
target_compile_definitions(vehicle_library_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
