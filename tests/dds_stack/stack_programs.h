// What the DDS-stack tests share: running a foreign program to its end, and a fleet's vehicle ids.
#pragma once

#include <stdio.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

namespace {

// A program's whole output; for the listeners, what they heard ("N frames from V vehicles, D detections").
struct Heard {
  long frames = -1;
  int vehicles = -1;
  long detections = -1;
  std::string output;
};

inline Heard Listen(const std::string& command) {
  Heard h;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) h.output.append(buf, n);
  pclose(p);
  std::smatch m;
  if (std::regex_search(h.output, m, std::regex(R"((\d+) frames from (\d+) vehicles, (\d+) detections)"))) {
    h.frames = std::stol(m[1]);
    h.vehicles = std::stoi(m[2]);
    h.detections = std::stol(m[3]);
  }
  return h;
}

// The ids of a fleet's vehicles once its launcher has started `n` of them (their node_<id>.log).
inline std::vector<std::string> FleetIds(const std::filesystem::path& out, size_t n) {
  std::vector<std::string> ids;
  for (int i = 0; i < 400 && ids.size() < n; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ids.clear();
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(out, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("node_", 0) == 0 && e.path().extension() == ".log") ids.push_back(name.substr(5, name.size() - 9));
    }
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace
