// libFuzzer entry point shared by every fuzz target. Built two ways (fuzz/CMakeLists.txt):
// with clang -fsanitize=fuzzer for real fuzzing (deploy/fuzz.sh), and with the standalone
// driver (standalone_driver.cc) for the short fuzz smoke ctest runs on every build.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
