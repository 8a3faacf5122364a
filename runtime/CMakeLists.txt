# runtime: DDS transport (two vendors behind one interface), QoS, link model, clock,
# fusion window, validation, node and fleet. Knows nothing of tensors.
file(READ ${PROJECT_SOURCE_DIR}/deploy/dds/cyclonedds.xml V2V_CYCLONE_XML)
file(READ ${PROJECT_SOURCE_DIR}/deploy/dds/fastdds.xml V2V_FASTDDS_XML)
file(READ ${PROJECT_SOURCE_DIR}/idl/v2v_messages.idl V2V_MESSAGES_IDL)
configure_file(transport/builtin_configs.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/runtime/transport/builtin_configs.h @ONLY)
configure_file(transport/v2v_messages_idl.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/runtime/transport/v2v_messages_idl.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/deploy/dds/cyclonedds.xml ${PROJECT_SOURCE_DIR}/deploy/dds/fastdds.xml ${PROJECT_SOURCE_DIR}/idl/v2v_messages.idl)

add_library(v2v_runtime STATIC qos.cc pose6.cc validation.cc predicted_objects.cc link/link_model.cc transport/transport.cc transport/security.cc
  transport/inprocess_transport.cc)
target_link_libraries(v2v_runtime PUBLIC v2v_core v2v_cdr PRIVATE v2v_transport_cyclone v2v_transport_fastdds)
# Public headers: messages, validation, QoS, link model, window, transport (not the vendor paths).
target_sources(v2v_runtime PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
  messages.h ros2_messages.h predicted_objects.h validation.h qos.h pose6.h sim_clock.h link/link_model.h window/fusion_window.h
  transport/transport.h transport/security.h transport/cdr.h)
v2v_target_warnings(v2v_runtime)

# The vehicle node, its MCAP recorder and the fleet launcher: the runtime's wiring. What senses is behind
# node/sensor_source.h (V2V-Sim's implementation is vehicle/sim_sensor_source.h).
add_library(v2v_node STATIC node/sweep_processor.cc node/ros2_sensor_input.cc node/dds_sensor_source.cc node/vehicle_node.cc node/writer_registry.cc
  record/foxglove_scene.cc record/detection_json.cc record/node_recorder.cc record/dds_replay.cc record/replay_run.cc fleet/fleet_launcher.cc fleet/fleet_progress.cc fleet/fleet_run_summary.cc bench/transport_probe.cc bench/transport_bench.cc)
target_link_libraries(v2v_node PUBLIC v2v_runtime v2v_settings PRIVATE v2v_mcap nlohmann_json::nlohmann_json OpenSSL::Crypto)
v2v_target_warnings(v2v_node)

# Each vendor backend is its own library so vendor headers stay in one translation unit.
add_library(v2v_transport_cyclone STATIC transport/cyclone_transport.cc transport/cyclone_raw_path.cc transport/cyclone_ros2.cc)
target_link_libraries(v2v_transport_cyclone PRIVATE v2v_core v2v_idl_cyclone v2v_ros2_idl_cyclone)
target_include_directories(v2v_transport_cyclone PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
v2v_target_warnings(v2v_transport_cyclone)
# Debian ships Cyclone's DDS Security plugins outside the loader's search path.
find_library(V2V_CYCLONE_SECURITY_AUTH dds_security_auth PATH_SUFFIXES libddsc0debian)
if(V2V_CYCLONE_SECURITY_AUTH)
  get_filename_component(V2V_CYCLONE_SECURITY_DIR ${V2V_CYCLONE_SECURITY_AUTH} DIRECTORY)
else()
  message(WARNING "Cyclone DDS Security plugins not found: --secure will fail on Cyclone")
  set(V2V_CYCLONE_SECURITY_DIR "")
endif()
target_compile_definitions(v2v_transport_cyclone PRIVATE V2V_CYCLONE_SECURITY_DIR="${V2V_CYCLONE_SECURITY_DIR}")

# The v2v messages as CDR (transport/cdr.h) through Fast DDS's generated types: its own library
# so that the fuzz target of the decoder builds without the transports.
add_library(v2v_cdr STATIC transport/fastdds_v2v_types.cc transport/fastdds_cdr.cc)
target_link_libraries(v2v_cdr PUBLIC v2v_core PRIVATE v2v_idl_fastdds)
target_include_directories(v2v_cdr PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
v2v_target_warnings(v2v_cdr)

add_library(v2v_transport_fastdds STATIC transport/fastdds_transport.cc transport/fastdds_raw_path.cc transport/fastdds_ros2.cc)
target_link_libraries(v2v_transport_fastdds PRIVATE v2v_core v2v_cdr v2v_idl_fastdds v2v_ros2_idl_fastdds)
target_include_directories(v2v_transport_fastdds PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
v2v_target_warnings(v2v_transport_fastdds)
