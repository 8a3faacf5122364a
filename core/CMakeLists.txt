# core: vocabulary types (poses, boxes, trajectories, sim time, Status). Eigen only.
add_library(v2v_core STATIC status.cc rotated_box.cc atomic_file.cc crc32c.cc stats.cc host_cpu.cc model_paths.cc executable_path.cc number_list.cc inference_precision.cc)
target_include_directories(v2v_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
# Public headers (installed under include/v2v/core, cmake/Package.cmake).
target_sources(v2v_core PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
  angle.h atomic_file.h crc32c.h executable_path.h number_list.h host_cpu.h inference_precision.h model_paths.h rotated_box.h se2.h se3.h sim_time.h stats.h status.h trajectory.h)
# Boost.CRC is header-only and used inside crc32c.cc alone: no consumer needs Boost.
target_link_libraries(v2v_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:Boost::headers>)
v2v_target_warnings(v2v_core)
include(GNUInstallDirs)
# Where the shipped weights are looked for after $V2V_MODELS_DIR and the working directory
# (core/model_paths.h): the install prefix, then this source tree.
set_source_files_properties(model_paths.cc PROPERTIES COMPILE_DEFINITIONS
  "V2V_INSTALL_MODELS_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/v2v/models\";V2V_SOURCE_MODELS_DIR=\"${PROJECT_SOURCE_DIR}/deploy/models\"")

# Settings declared once (core/setting.h) and their JSON form: spec files, reports' options.
add_library(v2v_settings STATIC setting.cc setting_json.cc host_cpu_json.cc)
target_link_libraries(v2v_settings PUBLIC v2v_core nlohmann_json::nlohmann_json)
v2v_target_warnings(v2v_settings)
