v2v_add_gtest(metrics_test UNIT metrics_test.cc bev_grid_test.cc grid_config_test.cc targets_test.cc own_footprint_test.cc paired_bootstrap_test.cc)
target_link_libraries(metrics_test PRIVATE v2v_metrics v2v_sim nlohmann_json::nlohmann_json)

add_executable(train_test train_test.cc)
target_link_libraries(train_test PRIVATE GTest::gtest_main v2v_train nlohmann_json::nlohmann_json)
target_compile_definitions(train_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
v2v_target_warnings(train_test)
gtest_discover_tests(train_test DISCOVERY_TIMEOUT 120 PROPERTIES LABELS integration TIMEOUT 600)

v2v_add_gtest(sparse_conv_test sparse_conv_test.cc)
target_link_libraries(sparse_conv_test PRIVATE v2v_pnp_net)

v2v_add_gtest(rate_plot_inputs_test UNIT rate_plot_inputs_test.cc)
target_link_libraries(rate_plot_inputs_test PRIVATE v2v_metrics_plot)

v2v_add_gtest(training_loop_test training_loop_test.cc)
target_link_libraries(training_loop_test PRIVATE v2v_train nlohmann_json::nlohmann_json)

v2v_add_gtest(inference_precision_test inference_precision_test.cc)
target_link_libraries(inference_precision_test PRIVATE v2v_pnp_net)
v2v_add_gtest(int8_head_test int8_head_test.cc)
target_link_libraries(int8_head_test PRIVATE v2v_pnp_net)
v2v_add_gtest(pnp_loss_test UNIT pnp_loss_test.cc)
target_link_libraries(pnp_loss_test PRIVATE v2v_pnp_net)
