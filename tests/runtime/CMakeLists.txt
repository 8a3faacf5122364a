v2v_add_gtest(transport_test UNIT transport_test.cc cdr_test.cc inprocess_transport_test.cc)
target_link_libraries(transport_test PRIVATE v2v_runtime)

v2v_add_gtest(runtime_logic_test UNIT predicted_objects_test.cc link_model_test.cc fusion_window_test.cc validation_test.cc rate_limiter_test.cc plausibility_test.cc sequence_claims_test.cc sender_bindings_test.cc)
target_link_libraries(runtime_logic_test PRIVATE v2v_runtime)

# Between two processes (the binary is its own peer): its own main.
add_executable(transport_probe_test transport_probe_test.cc)
target_link_libraries(transport_probe_test PRIVATE GTest::gtest v2v_node nlohmann_json::nlohmann_json)
v2v_target_warnings(transport_probe_test)
gtest_discover_tests(transport_probe_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 120)

v2v_add_gtest(fleet_progress_test UNIT fleet_progress_test.cc fleet_launcher_test.cc fleet_run_summary_test.cc dds_replay_plan_test.cc)
target_link_libraries(fleet_progress_test PRIVATE v2v_node nlohmann_json::nlohmann_json)

# Multi-process integration tests (real processes over loopback DDS).
add_executable(fleet_test fleet_test.cc)
target_link_libraries(fleet_test PRIVATE GTest::gtest_main v2v_runtime nlohmann_json::nlohmann_json)
target_compile_definitions(fleet_test PRIVATE V2V_BINARY="$<TARGET_FILE:v2v>")
add_dependencies(fleet_test v2v)
v2v_target_warnings(fleet_test)
gtest_discover_tests(fleet_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)

# The fleet across network namespaces (skipped without root / netns support).
add_executable(netns_fleet_test netns_fleet_test.cc)
target_link_libraries(netns_fleet_test PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(netns_fleet_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}" V2V_BINARY="$<TARGET_FILE:v2v>")
add_dependencies(netns_fleet_test v2v)
v2v_target_warnings(netns_fleet_test)
gtest_discover_tests(netns_fleet_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)

# DDS Security, both vendors and both cross-vendor directions (makes its own fleet PKI).
add_executable(secure_transport_test secure_transport_test.cc)
target_link_libraries(secure_transport_test PRIVATE GTest::gtest_main v2v_runtime)
target_compile_definitions(secure_transport_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
v2v_target_warnings(secure_transport_test)
gtest_discover_tests(secure_transport_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300)

add_executable(secure_fleet_test secure_fleet_test.cc)
target_link_libraries(secure_fleet_test PRIVATE GTest::gtest_main v2v_runtime nlohmann_json::nlohmann_json)
target_compile_definitions(secure_fleet_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}" V2V_BINARY="$<TARGET_FILE:v2v>")
add_dependencies(secure_fleet_test v2v)
v2v_target_warnings(secure_fleet_test)
gtest_discover_tests(secure_fleet_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)

v2v_add_gtest(ros2_sensor_input_test UNIT ros2_sensor_input_test.cc dds_sensor_source_test.cc)
target_link_libraries(ros2_sensor_input_test PRIVATE v2v_node)

v2v_add_gtest(vehicle_node_test UNIT vehicle_node_test.cc vehicle_node_inprocess_test.cc writer_registry_test.cc foxglove_scene_test.cc)
target_link_libraries(vehicle_node_test PRIVATE v2v_node v2v_mcap OpenSSL::Crypto nlohmann_json::nlohmann_json)
