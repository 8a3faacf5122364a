// SimBench on the smallest run: every stage reported and timed, sweeps with points, the index
// of one snippet with its samples; nonsense options refused.
#include "sim/sim_bench.h"

#include <gtest/gtest.h>

#include <map>

namespace v2v::sim {
namespace {

TEST(SimBenchTest, EveryStageIsMeasuredAndReported) {
  SimBenchOptions o;
  o.sweeps = 1;
  o.snippets = 1;
  std::map<std::string, int> last;
  o.progress = [&](const std::string& stage, int done, int total) {
    EXPECT_LE(done, total);
    last[stage] = done;
  };
  const auto j = RunSimBench(SimConfig(), o);
  ASSERT_TRUE(j.ok()) << j.status().message();
  for (const char* key : {"raycast_threads_1", "raycast_threads_2"}) {
    EXPECT_EQ((*j)[key]["sweeps"].get<int>(), 1);
    EXPECT_GT((*j)[key]["points_per_sweep"].get<int64_t>(), 1000) << key;
    EXPECT_GT((*j)[key]["rays_per_sweep"].get<int64_t>(), (*j)[key]["points_per_sweep"].get<int64_t>()) << "some rays hit nothing";
    EXPECT_GT((*j)[key]["ms_per_sweep"].get<double>(), 0.0);
  }
  EXPECT_EQ((*j)["raycast_threads_1"]["points_per_sweep"], (*j)["raycast_threads_2"]["points_per_sweep"])
      << "the same sweep whatever the threads";
  EXPECT_GT((*j)["dense_scene"]["actors"].get<int>(), 0);
  EXPECT_EQ((*j)["index"]["snippets"].get<int>(), 1);
  EXPECT_GT((*j)["index"]["samples"].get<int>(), 0);
  EXPECT_EQ(last.size(), 3u) << "two ray-casting stages and the index";
  const std::string table = SimBenchTable(*j);
  for (const char* row : {"| ray casting, 1 core |", "| 64x2048 sweep, dense scene, 2 threads |", "| label/track index, 1 snippets |"})
    EXPECT_NE(table.find(row), std::string::npos) << row << "\n" << table;
  o.sweeps = 0;
  EXPECT_FALSE(RunSimBench(SimConfig(), o).ok());
}

}  // namespace
}  // namespace v2v::sim
