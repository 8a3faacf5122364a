# core: vocabulary types (poses, boxes, trajectories, sim time, Status). Eigen only.
add_library(v2v_core STATIC status.cc rotated_box.cc atomic_file.cc crc32c.cc stats.cc host_cpu.cc)
target_include_directories(v2v_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(v2v_core PUBLIC Eigen3::Eigen)
v2v_target_warnings(v2v_core)
