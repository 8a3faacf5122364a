# Plain DDS programs built from the IDL alone (each vendor's code generator, no v2v
# library), and tests in which they read a running fleet's DetectionFrames and, as a ROS 2
# stack would, its Autoware PredictedObjects; and one that plays recorded sweeps as a LiDAR driver
# and a localiser would, for nodes that sense over DDS.
set(V2V_IDL ${PROJECT_SOURCE_DIR}/idl/v2v_messages.idl)

idlc_generate(TARGET idl_only_cyclone_types FILES ${V2V_IDL})
add_executable(idl_listener_cyclone idl_listener_cyclone.c)
target_link_libraries(idl_listener_cyclone PRIVATE idl_only_cyclone_types CycloneDDS::ddsc)

# A rogue participant of the same kind: forgeries of each attack class (issue 25) on a fleet's topic.
add_executable(idl_attacker_cyclone idl_attacker_cyclone.cpp)
target_link_libraries(idl_attacker_cyclone PRIVATE idl_only_cyclone_types CycloneDDS::ddsc Boost::headers)

set(IDL_ONLY_FASTDDS_DIR ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(IDL_ONLY_FASTDDS_SOURCES ${IDL_ONLY_FASTDDS_DIR}/v2v_messages.cxx ${IDL_ONLY_FASTDDS_DIR}/v2v_messagesPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${IDL_ONLY_FASTDDS_SOURCES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${IDL_ONLY_FASTDDS_DIR}
  COMMAND ${FASTDDSGEN} -replace -d ${IDL_ONLY_FASTDDS_DIR} ${V2V_IDL} > ${IDL_ONLY_FASTDDS_DIR}/fastddsgen.log
  DEPENDS ${V2V_IDL}
  COMMENT "fastddsgen v2v_messages.idl (IDL-only listener)"
  VERBATIM)
add_executable(idl_listener_fastdds idl_listener_fastdds.cpp ${IDL_ONLY_FASTDDS_SOURCES})
target_include_directories(idl_listener_fastdds SYSTEM PRIVATE ${IDL_ONLY_FASTDDS_DIR})
target_link_libraries(idl_listener_fastdds PRIVATE fastrtps fastcdr)

# ROS 2 programs built from idl/ros2/ alone (the generated types of idl/ros2/CMakeLists.txt).
add_executable(ros2_listener_cyclone ros2_listener_cyclone.c)
target_link_libraries(ros2_listener_cyclone PRIVATE v2v_ros2_idl_cyclone CycloneDDS::ddsc m)
add_executable(ros2_sensor_player_cyclone ros2_sensor_player_cyclone.c)
target_link_libraries(ros2_sensor_player_cyclone PRIVATE v2v_ros2_idl_cyclone CycloneDDS::ddsc m)
add_executable(ros2_sensor_player_fastdds ros2_sensor_player_fastdds.cpp)
target_link_libraries(ros2_sensor_player_fastdds PRIVATE v2v_ros2_idl_fastdds)
add_executable(ros2_listener_fastdds ros2_listener_fastdds.cpp)
target_link_libraries(ros2_listener_fastdds PRIVATE v2v_ros2_idl_fastdds)

add_executable(dds_stack_test dds_stack_test.cc)
target_link_libraries(dds_stack_test PRIVATE GTest::gtest_main)
target_include_directories(dds_stack_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(dds_stack_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}" V2V_BINARY="$<TARGET_FILE:v2v>"
  CYCLONE_LISTENER="$<TARGET_FILE:idl_listener_cyclone>" FASTDDS_LISTENER="$<TARGET_FILE:idl_listener_fastdds>"
  ROS2_CYCLONE_LISTENER="$<TARGET_FILE:ros2_listener_cyclone>" ROS2_FASTDDS_LISTENER="$<TARGET_FILE:ros2_listener_fastdds>"
  ROS2_CYCLONE_PLAYER="$<TARGET_FILE:ros2_sensor_player_cyclone>" ROS2_FASTDDS_PLAYER="$<TARGET_FILE:ros2_sensor_player_fastdds>")
add_dependencies(dds_stack_test v2v idl_listener_cyclone idl_listener_fastdds ros2_listener_cyclone ros2_listener_fastdds
  ros2_sensor_player_cyclone ros2_sensor_player_fastdds)
v2v_target_warnings(dds_stack_test)
gtest_discover_tests(dds_stack_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300)

# The attack suite compares an attacked fleet with a clean one run just before it: alone on
# the host (RUN_SERIAL), so other tests' load does not move the comparison.
add_executable(attack_suite_test attack_suite_test.cc)
target_link_libraries(attack_suite_test PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(attack_suite_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(attack_suite_test PRIVATE V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}" V2V_BINARY="$<TARGET_FILE:v2v>"
  IDL_ATTACKER="$<TARGET_FILE:idl_attacker_cyclone>")
add_dependencies(attack_suite_test v2v idl_attacker_cyclone)
v2v_target_warnings(attack_suite_test)
gtest_discover_tests(attack_suite_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)
