# What `cmake --install build --prefix P` puts under P, and the CMake package a consumer
# finds with find_package(v2v) (tests/package/ builds one against an installed prefix):
#   bin/v2v                          the binary
#   lib/libv2v_*.a                   core, compression (+ the learned codec), runtime and the
#                                    vendor transports and generated IDL types they link
#   include/v2v/{core,compression,runtime}/...  their public headers (#include "runtime/validation.h"
#                                    with include/v2v on the path, as inside this tree)
#   lib/cmake/v2v/                   v2vConfig.cmake: targets v2v::core, v2v::compression,
#                                    v2v::learned_codec, v2v::runtime (and their dependencies)
#   share/v2v/{models,configs,idl,dds}  shipped weights, configs, the wire IDL, vendor XML
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(V2V_EXPORTED_TARGETS
  v2v_core v2v_compression v2v_hyper_synthesis v2v_learned_codec v2v_runtime
  # linked by v2v_runtime's static archive: a consumer's link needs them too
  v2v_cdr v2v_transport_cyclone v2v_transport_fastdds v2v_idl_cyclone v2v_idl_fastdds v2v_ros2_idl_cyclone v2v_ros2_idl_fastdds)
foreach(t IN LISTS V2V_EXPORTED_TARGETS)
  string(REGEX REPLACE "^v2v_" "" name ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${name})
endforeach()

install(TARGETS v2v RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${V2V_EXPORTED_TARGETS} EXPORT v2vTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/v2v
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/v2v)

set(V2V_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/v2v)
install(EXPORT v2vTargets NAMESPACE v2v:: DESTINATION ${V2V_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/v2vConfig.cmake.in ${PROJECT_BINARY_DIR}/v2vConfig.cmake
  INSTALL_DESTINATION ${V2V_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/v2vConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/v2vConfig.cmake ${PROJECT_BINARY_DIR}/v2vConfigVersion.cmake DESTINATION ${V2V_CMAKE_DIR})

# The shipped weights and their manifests, found by every command (core/model_paths.h).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/v2v/models)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/v2v/configs)
install(FILES ${PROJECT_SOURCE_DIR}/idl/v2v_messages.idl DESTINATION ${CMAKE_INSTALL_DATADIR}/v2v/idl)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/dds/cyclonedds.xml ${PROJECT_SOURCE_DIR}/deploy/dds/fastdds.xml
  DESTINATION ${CMAKE_INSTALL_DATADIR}/v2v/dds)
