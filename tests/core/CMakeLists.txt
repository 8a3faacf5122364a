v2v_add_gtest(core_test UNIT number_list_test.cc status_test.cc sim_time_test.cc se2_test.cc se3_test.cc rotated_box_test.cc
  trajectory_test.cc atomic_file_test.cc stats_test.cc setting_test.cc host_cpu_test.cc)
target_link_libraries(core_test PRIVATE v2v_core v2v_settings)
