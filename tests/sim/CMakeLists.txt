v2v_add_gtest(sim_test UNIT sim_config_test.cc scene_test.cc lidar_test.cc labels_test.cc sdv_selection_test.cc
  noise_test.cc dataset_test.cc pcd_export_test.cc frame_export_test.cc sim_bench_test.cc)
target_link_libraries(sim_test PRIVATE v2v_sim v2v_sim_pcd v2v_sim_bench)
target_compile_definitions(sim_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
