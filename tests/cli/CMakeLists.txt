v2v_add_gtest(cli_test cli_test.cc)
target_compile_definitions(cli_test PRIVATE V2V_BINARY="$<TARGET_FILE:v2v>" V2V_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test v2v)
target_include_directories(cli_test PRIVATE ${PROJECT_SOURCE_DIR})
