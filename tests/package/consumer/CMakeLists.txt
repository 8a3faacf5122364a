# A project outside v2v: it knows the installed prefix only (CMAKE_PREFIX_PATH), as a vehicle
# stack's package would. Built and run by tests/package/install_and_consume.sh.
cmake_minimum_required(VERSION 3.25)
project(v2v_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(v2v 0.1 REQUIRED)

add_executable(receive_and_decode receive_and_decode.cc)
target_link_libraries(receive_and_decode PRIVATE v2v::runtime v2v::learned_codec)
target_compile_definitions(receive_and_decode PRIVATE V2V_INSTALLED_MODELS_DIR="${v2v_MODELS_DIR}")
