cmake_minimum_required(VERSION 3.25)
project(v2v VERSION 0.1.0 LANGUAGES C CXX)

# v2v: V2VNet cooperative perception as a distributed DDS runtime. See README.md and
# ../shared/DESIGN.md. Modules are static libraries whose dependency arrows point one way:
#   core <- sim, perception, compression <- aggregation <- runtime <- cli

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release, Debug, RelWithDebInfo)" FORCE)
endif()

option(V2V_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(V2V_TSAN "Build with ThreadSanitizer (the threaded unit tests; deploy/sanitizers/run_tier.sh tsan)" OFF)
option(V2V_BUILD_TESTS "Build the GoogleTest suite" ON)
# Fuzzing build (clang only): the libFuzzer targets and the libraries they link; see deploy/fuzz.sh.
option(V2V_FUZZ "Build only the libFuzzer targets (clang, -fsanitize=fuzzer)" OFF)

include(cmake/Dependencies.cmake)
include(cmake/Warnings.cmake)

if(V2V_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(V2V_TSAN)
  if(V2V_SANITIZE)
    message(FATAL_ERROR "V2V_TSAN and V2V_SANITIZE cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

if(V2V_FUZZ)
  # vptr checks need RTTI of libtorch's (gcc-built) classes: off.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(core)
  add_subdirectory(compression)
  add_subdirectory(mcap)
  add_subdirectory(idl)
  add_subdirectory(runtime)  # for v2v_cdr (fuzz_cdr); only what a fuzz target links is built
  add_subdirectory(fuzz)
  return()
endif()

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(compression)
add_subdirectory(mcap)
add_subdirectory(aggregation)
add_subdirectory(idl)
add_subdirectory(runtime)
add_subdirectory(vehicle)
add_subdirectory(cli)
include(cmake/Package.cmake)

if(V2V_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
  add_subdirectory(fuzz)
endif()
