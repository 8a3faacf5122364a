// The fleet's live progress from the nodes' growing metrics files: complete lines only,
// missing files and junk skipped, late sweeps and ETA from what has been read.
#include "runtime/fleet/fleet_progress.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace v2v::runtime {
namespace {

namespace fs = std::filesystem;

TEST(FleetProgressTest, CountsCompleteSweepLinesAsTheNodesWriteThem) {
  const fs::path d = fs::temp_directory_path() / ("v2v_progress_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const std::string a = (d / "node_1.jsonl").string(), b = (d / "node_2.jsonl").string();
  FleetProgressTracker t({a, b, (d / "never_started.jsonl").string()}, 6, 20.0);
  EXPECT_EQ(t.Poll(1.0).sweeps_done, 0u);
  {
    std::ofstream f(a);
    f << R"({"type":"sweep","frame":0,"fused":1,"lateness_ms":3,"t_ns":0})" << "\n"
      << "not json\n"
      << R"({"type":"sweep","frame":1,"fused":2,"lateness_ms":45,"t_ns":100000000})" << "\n"
      << R"({"type":"sweep","frame":2,"fu)";  // the node is still writing this one
  }
  FleetProgress p = t.Poll(2.0);
  EXPECT_EQ(p.sweeps_done, 2u);
  EXPECT_EQ(p.late_sweeps, 1u);
  EXPECT_DOUBLE_EQ(p.fused_per_sweep, 1.5);
  EXPECT_NEAR(p.sim_s, 0.1, 1e-9);
  {
    std::ofstream f(a, std::ios::app);
    f << R"(sed":0,"lateness_ms":0,"t_ns":200000000})" << "\n";
    std::ofstream g(b);
    g << R"({"type":"sweep","frame":0,"fused":3,"lateness_ms":0,"t_ns":0})" << "\n"
      << R"({"type":"summary","sweeps":1})" << "\n";
  }
  p = t.Poll(4.0);
  EXPECT_EQ(p.sweeps_done, 4u);
  EXPECT_EQ(p.late_sweeps, 1u);
  EXPECT_DOUBLE_EQ(p.fused_per_sweep, 6.0 / 4.0);
  EXPECT_NEAR(p.sim_s, 0.2, 1e-9);
  EXPECT_NEAR(p.eta_s, 2.0 * 2 / 4, 1e-9) << "4 of 6 sweeps in the 2 s since the first: 1 s left";
  EXPECT_NE(ToString(p).find("sweeps 4/6"), std::string::npos) << ToString(p);
  fs::remove_all(d);
}

}  // namespace
}  // namespace v2v::runtime
