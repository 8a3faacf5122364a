# core: vocabulary types (poses, boxes, trajectories, sim time, Status). Eigen only.
add_library(v2v_core STATIC status.cc rotated_box.cc atomic_file.cc crc32c.cc stats.cc host_cpu.cc model_paths.cc)
target_include_directories(v2v_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(v2v_core PUBLIC Eigen3::Eigen)
v2v_target_warnings(v2v_core)
include(GNUInstallDirs)
# Where the shipped weights are looked for after $V2V_MODELS_DIR and the working directory
# (core/model_paths.h): the install prefix, then this source tree.
set_source_files_properties(model_paths.cc PROPERTIES COMPILE_DEFINITIONS
  "V2V_INSTALL_MODELS_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/v2v/models\";V2V_SOURCE_MODELS_DIR=\"${PROJECT_SOURCE_DIR}/deploy/models\"")
