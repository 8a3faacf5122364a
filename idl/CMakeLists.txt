# Generated DDS types, built from v2v_messages.idl at build time (never committed):
# Cyclone DDS C types via idlc, Fast DDS C++ types via fastddsgen.
set(V2V_IDL ${CMAKE_CURRENT_SOURCE_DIR}/v2v_messages.idl)

idlc_generate(TARGET v2v_idl_cyclone_gen FILES ${V2V_IDL})
add_library(v2v_idl_cyclone STATIC)
# The generated sources compile into this archive; the generator target is build-only.
target_link_libraries(v2v_idl_cyclone PRIVATE $<BUILD_INTERFACE:v2v_idl_cyclone_gen> PUBLIC CycloneDDS::ddsc)
target_include_directories(v2v_idl_cyclone PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)

set(FASTDDS_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(FASTDDS_GEN_SOURCES ${FASTDDS_GEN_DIR}/v2v_messages.cxx ${FASTDDS_GEN_DIR}/v2v_messagesPubSubTypes.cxx)
find_program(FASTDDSGEN fastddsgen REQUIRED)
add_custom_command(
  OUTPUT ${FASTDDS_GEN_SOURCES} ${FASTDDS_GEN_DIR}/v2v_messages.h ${FASTDDS_GEN_DIR}/v2v_messagesPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FASTDDS_GEN_DIR}
  COMMAND ${FASTDDSGEN} -replace -d ${FASTDDS_GEN_DIR} ${V2V_IDL} > ${FASTDDS_GEN_DIR}/fastddsgen.log
  DEPENDS ${V2V_IDL}
  COMMENT "fastddsgen v2v_messages.idl"
  VERBATIM)
add_library(v2v_idl_fastdds STATIC ${FASTDDS_GEN_SOURCES})
target_include_directories(v2v_idl_fastdds SYSTEM PUBLIC $<BUILD_INTERFACE:${FASTDDS_GEN_DIR}>)
target_link_libraries(v2v_idl_fastdds PUBLIC fastrtps fastcdr)
add_subdirectory(ros2)
