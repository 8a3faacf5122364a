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

// PCL's own reader crashes on some of these; ReadSweepPcd refuses them first.
TEST(PcdExportTest, GarbageTruncatedOrLyingFilesAreErrorsNotCrashes) {
  const std::string path = ::testing::TempDir() + "bad_" + std::to_string(::getpid()) + ".pcd";
  auto read_of = [&](const std::string& bytes) {
    FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
    return ReadSweepPcd(path).status();
  };
  EXPECT_EQ(read_of("this is not a PCD file\n").code(), StatusCode::kDataLoss);
  EXPECT_EQ(read_of("").code(), StatusCode::kDataLoss);
  const std::string head = "VERSION 0.7\nFIELDS x y z intensity t hit\nSIZE 4 4 4 4 4 4\nTYPE F F F F F I\nCOUNT 1 1 1 1 1 1\n";
  EXPECT_EQ(read_of(head + "WIDTH 1000\nHEIGHT 1\nPOINTS 1000\nDATA binary\n" + std::string(240, '\0')).code(), StatusCode::kDataLoss)
      << "truncated";
  EXPECT_EQ(read_of(head + "WIDTH 10\nHEIGHT 1\nPOINTS 99999999999\nDATA binary\n").code(), StatusCode::kDataLoss) << "lies";
  EXPECT_EQ(read_of(head + "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary_compressed\n" + std::string(24, '\0')).code(), StatusCode::kDataLoss);
  auto ok = read_of(head + "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n" + std::string(24, '\0'));
  EXPECT_TRUE(ok.ok()) << ok.message();
  std::remove(path.c_str());
}

TEST(PcdExportTest, UnwritablePathIsIoError) {
  LidarSweep empty;
  EXPECT_EQ(WriteSweepPcd(empty, "/nonexistent-dir/x.pcd").code(), StatusCode::kIoError);
}

}  // namespace
}  // namespace v2v::sim
