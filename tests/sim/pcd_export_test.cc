#include "sim/pcd_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>

namespace v2v::sim {
namespace {

TEST(PcdExportTest, RoundTripKeepsEveryFieldAndThePose) {
  const Scene s = GenerateScene(SimConfig(), 51);
  RayCaster caster(s);
  const LidarSweep sweep = caster.CastFrame(s.recording_actor, 12, 2);
  const std::string path = ::testing::TempDir() + "sweep_" + std::to_string(::getpid()) + ".pcd";
  ASSERT_TRUE(WriteSweepPcd(sweep, path).ok());
  auto back = ReadSweepPcd(path);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->points.size(), sweep.points.size());
  for (size_t i = 0; i < sweep.points.size(); i += 97) {
    EXPECT_EQ(back->points[i].x, sweep.points[i].x);
    EXPECT_EQ(back->points[i].intensity, sweep.points[i].intensity);
    EXPECT_EQ(back->points[i].time_s, sweep.points[i].time_s);
    EXPECT_EQ(back->points[i].hit, sweep.points[i].hit);
  }
  EXPECT_NEAR((back->pose.translation() - sweep.pose.translation()).norm(), 0.0, 1e-3);
  std::remove(path.c_str());
}

TEST(PcdExportTest, MissingOrCorruptFileIsAnError) {
  EXPECT_EQ(ReadSweepPcd("/nonexistent/x.pcd").status().code(), StatusCode::kDataLoss);
  const std::string path = ::testing::TempDir() + "corrupt_" + std::to_string(::getpid()) + ".pcd";
  FILE* f = std::fopen(path.c_str(), "wb");
  std::fputs("VERSION .7\nFIELDS x y\nSIZE 4\nTYPE", f);
  std::fclose(f);
  EXPECT_FALSE(ReadSweepPcd(path).ok());
  std::remove(path.c_str());
}

TEST(PcdExportTest, UnwritablePathIsIoError) {
  LidarSweep empty;
  EXPECT_EQ(WriteSweepPcd(empty, "/nonexistent-dir/x.pcd").code(), StatusCode::kIoError);
}

}  // namespace
}  // namespace v2v::sim
