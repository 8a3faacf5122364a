// Helpers of the multi-process runtime tests (real `v2v` processes): a per-test temporary
// directory, a shell command's exit code, and the JSON files the processes write.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include <gtest/gtest.h>

namespace v2v::runtime::test_util {

// A fresh, empty directory unique to this test process.
inline std::filesystem::path TempDir(const std::string& name) {
  std::filesystem::path d = std::filesystem::path(::testing::TempDir()) / ("v2v_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The command's exit status (-1 if it did not exit normally).
inline int Shell(const std::string& cmd) {
  const int s = std::system(cmd.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

// The file parsed as JSON; a discarded value if it is missing or malformed.
inline nlohmann::json ReadJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in, nullptr, false);
}

// The last line of a JSON-lines file (a node's summary), parsed; discarded if none.
inline nlohmann::json LastJsonLine(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line, last;
  while (std::getline(in, line)) last = line;
  return nlohmann::json::parse(last, nullptr, false);
}

}  // namespace v2v::runtime::test_util
