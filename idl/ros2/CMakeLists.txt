# ROS 2 / Autoware message types as DDS types (README.md here): Cyclone DDS C types via idlc,
# Fast DDS C++ types via fastddsgen, generated at build time into their own directories (the
# generated headers have the packages' generic names: std_msgs.h, ...).
set(V2V_ROS2_PACKAGES builtin_interfaces std_msgs geometry_msgs sensor_msgs nav_msgs unique_identifier_msgs
  autoware_perception_msgs vision_msgs)
set(V2V_ROS2_IDL_FILES)
foreach(p IN LISTS V2V_ROS2_PACKAGES)
  list(APPEND V2V_ROS2_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/${p}.idl)
endforeach()

idlc_generate(TARGET v2v_ros2_idl_cyclone_gen FILES ${V2V_ROS2_IDL_FILES} INCLUDES ${CMAKE_CURRENT_SOURCE_DIR})
add_library(v2v_ros2_idl_cyclone STATIC)
target_link_libraries(v2v_ros2_idl_cyclone PRIVATE $<BUILD_INTERFACE:v2v_ros2_idl_cyclone_gen> PUBLIC CycloneDDS::ddsc)
target_include_directories(v2v_ros2_idl_cyclone PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)

set(V2V_ROS2_FASTDDS_DIR ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(V2V_ROS2_FASTDDS_SOURCES)
foreach(p IN LISTS V2V_ROS2_PACKAGES)
  set(out ${V2V_ROS2_FASTDDS_DIR}/${p}.cxx ${V2V_ROS2_FASTDDS_DIR}/${p}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${out} ${V2V_ROS2_FASTDDS_DIR}/${p}.h ${V2V_ROS2_FASTDDS_DIR}/${p}PubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${V2V_ROS2_FASTDDS_DIR}
    COMMAND ${FASTDDSGEN} -replace -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${V2V_ROS2_FASTDDS_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/${p}.idl > ${V2V_ROS2_FASTDDS_DIR}/fastddsgen_${p}.log
    DEPENDS ${V2V_ROS2_IDL_FILES}
    COMMENT "fastddsgen ros2/${p}.idl"
    VERBATIM)
  list(APPEND V2V_ROS2_FASTDDS_SOURCES ${out})
endforeach()
add_library(v2v_ros2_idl_fastdds STATIC ${V2V_ROS2_FASTDDS_SOURCES})
target_include_directories(v2v_ros2_idl_fastdds SYSTEM PUBLIC $<BUILD_INTERFACE:${V2V_ROS2_FASTDDS_DIR}>)
target_link_libraries(v2v_ros2_idl_fastdds PUBLIC fastrtps fastcdr)
