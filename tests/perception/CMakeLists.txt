v2v_add_gtest(metrics_test metrics_test.cc bev_grid_test.cc)
target_link_libraries(metrics_test PRIVATE v2v_metrics v2v_sim)
