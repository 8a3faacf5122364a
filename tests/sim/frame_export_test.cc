// `v2v sim export` as a library call: the frame's files appear together or not at all.
#include "sim/frame_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "sim/pcd_export.h"

namespace v2v::sim {
namespace {

namespace fs = std::filesystem;

TEST(FrameExportTest, WritesEverySweepLabelsAndConfigOrNothing) {
  SdvFrameOptions o;
  o.seed = 51;
  o.frame = 12;
  o.max_sdvs = 0;  // the recording vehicle alone
  int progress = 0;
  auto f = CastSdvFrame(SimConfig(), o, [&](int done, int total) { progress = done * 10 + total; });
  ASSERT_TRUE(f.ok()) << f.status();
  const Scene& s = f->scene;
  ASSERT_EQ(f->sdvs, std::vector<int>{s.recording_actor});
  ASSERT_EQ(f->sweeps.size(), 1u);
  EXPECT_EQ(progress, 11);
  const LidarSweep& sweep = f->sweeps[0];
  o.frame = SimConfig().NumFrames();
  EXPECT_EQ(CastSdvFrame(SimConfig(), o).status().code(), StatusCode::kOutOfRange);
  const fs::path dir = fs::path(::testing::TempDir()) / ("frame_export_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ASSERT_TRUE(ExportFrame(SimConfig(), s, 12, {s.recording_actor}, {sweep}, dir.string()).ok());
  EXPECT_TRUE(fs::exists(dir / "labels.json"));
  EXPECT_TRUE(fs::exists(dir / "config.json"));
  auto back = ReadSweepPcd((dir / ("sweep_sdv" + std::to_string(s.recording_actor) + ".pcd")).string());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->points.size(), sweep.points.size());
  // A directory with files is refused and kept as it was.
  const Status again = ExportFrame(SimConfig(), s, 12, {s.recording_actor}, {sweep}, dir.string());
  EXPECT_EQ(again.code(), StatusCode::kFailedPrecondition);
  EXPECT_TRUE(fs::exists(dir / "labels.json"));
  EXPECT_EQ(ExportFrame(SimConfig(), s, 12, {s.recording_actor, 3}, {sweep}, (dir / "x").string()).code(), StatusCode::kInvalidArgument);
  // Where the target cannot be made, no staging directory stays behind.
  const fs::path blocked = dir / "labels.json" / "sub";
  EXPECT_FALSE(ExportFrame(SimConfig(), s, 12, {s.recording_actor}, {sweep}, blocked.string()).ok());
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find(".partial-"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace v2v::sim
