// Whole fleets of real vehicle processes: V2V-Sim sensor -> BEV -> backbone -> learned
// codec -> DDS -> link model -> window -> decode -> V2VNet -> output network -> DDS, scored
// online. With the ideal link and synchronised triggers the distributed path must compute
// exactly what the offline path computes (`v2v fleet --verify`), also while a rogue
// participant replays corrupted copies of every frame it hears.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <nlohmann/json.hpp>
#include <thread>

#include "runtime/transport/transport.h"
#include "runtime/qos.h"
#include "tests/cli_run.h"

namespace v2v::runtime {
namespace {

namespace fs = std::filesystem;
using testing_support::V2v;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("v2v_e2e_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in, nullptr, false);
}

std::string VerifiedFleetArgs(const fs::path& out, const std::string& suffix, const std::string& method = "v2vnet+codec") {
  const std::string models = std::string(V2V_SOURCE_DIR) + "/deploy/models/";
  // Slow motion with a long start-up: the check compares every frame, so none may be late
  // even on a loaded 2-core machine.
  return "fleet --method " + method + " --sdvs 3 --frames 3 --time-scale 0.05 --startup 20 --link ideal --sync-triggers "
         "--verify --backbone " + models + "pretrain/model.pt --fusion-weights " + models + "delay/model.pt --codec-weights " +
         models + "codec_joint/model.pt --lidar-weights " + models + "lidar/model.pt --out " + out.string() + " --topic-suffix " + suffix;
}

void ExpectConsistentAndScored(const nlohmann::json& r) {
  ASSERT_TRUE(r.is_object());
  EXPECT_TRUE(r["totals"]["all_ok"].get<bool>());
  EXPECT_EQ(r["method"], "v2vnet+codec");
  const auto& c = r["consistency"];
  EXPECT_TRUE(c["ok"].get<bool>()) << c.dump();
  EXPECT_EQ(c["frames_compared"].get<int>(), 9);
  EXPECT_EQ(c["bitstream_mismatches"].get<int>(), 0);
  const auto& a = r["accuracy"];
  EXPECT_EQ(a["frames_scored"].get<int>(), 9);
  EXPECT_EQ(a["frames_missing"].get<int>(), 0);
  EXPECT_GT(a["ap50"].get<double>(), 50.0) << "the shipped weights detect the cars around the fleet";
  EXPECT_GT(r["totals"]["fused_per_sweep"].get<double>(), 1.0);
  for (const char* stage : {"sense", "voxelize", "backbone", "encode", "decode", "aggregate", "head"})
    EXPECT_GT(r["totals"]["stage_cpu_ms_per_sweep"].value(stage, 0.0), 0.0) << stage;
}

// With --prerender: the nodes replay sweeps cast before the epoch, the same bit for bit (the
// methods below cast live).
TEST(FleetEndToEndTest, DistributedPathReproducesTheOfflinePath) {
  const fs::path d = TempDir("verify");
  const auto run = V2v(VerifiedFleetArgs(d, "_e" + std::to_string(::getpid())) + " --prerender");
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("IDENTICAL"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("online score"), std::string::npos) << run.output;
  ExpectConsistentAndScored(ReadJson(d / "report.json"));
  const nlohmann::json spec = ReadJson(d / "fleet.json");
  EXPECT_TRUE(spec.value("prerender", false)) << spec.dump();
  std::ifstream log(d / ("node_" + std::to_string(ReadJson(d / "report.json")["sdvs"][0].get<int>()) + ".log"));
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("ray-cast 7 sweeps before the epoch"), std::string::npos) << text;
  fs::remove_all(d);
}

// Every other method through the same check: the nodes and the offline reference run the one
// implementation of each method (aggregation/fusion_method.h), so what differs is only the
// distributed path. "mixed" sends LiDAR, learned-coded features and outputs in one fleet.
class VerifiedMethodTest : public ::testing::TestWithParam<const char*> {};

TEST_P(VerifiedMethodTest, DistributedPathReproducesTheOfflinePath) {
  const std::string method = GetParam();
  std::string tag = method;
  for (char& c : tag)
    if (c == '+') c = '_';
  const fs::path d = TempDir("verify_" + tag);
  const auto run = V2v(VerifiedFleetArgs(d, "_m" + tag + std::to_string(::getpid()), method));
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("IDENTICAL"), std::string::npos) << run.output;
  const nlohmann::json r = ReadJson(d / "report.json");
  ASSERT_TRUE(r.is_object());
  EXPECT_EQ(r["method"], method);
  const auto& c = r["consistency"];
  EXPECT_TRUE(c["ok"].get<bool>()) << c.dump();
  EXPECT_EQ(c["frames_compared"].get<int>(), 9);
  EXPECT_EQ(c["bitstream_mismatches"].get<int>(), 0);
  EXPECT_EQ(r["accuracy"]["frames_scored"].get<int>(), 9);
  EXPECT_GT(r["accuracy"]["ap50"].get<double>(), 50.0);
  if (method == "nofusion") EXPECT_EQ(r["totals"]["fused_per_sweep"].get<double>(), 0.0) << "nothing is sent";
  else EXPECT_GT(r["totals"]["fused_per_sweep"].get<double>(), 1.0);
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, VerifiedMethodTest,
                         ::testing::Values("nofusion", "output", "lidar", "v2vnet", "mixed", "v2vnet+quant8"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           std::string n = i.param;
                           for (char& c : n)
                             if (c == '+') c = '_';
                           return n;
                         });

// A participant that hears every FeatureFrame and publishes corrupted copies of it, one per
// validation class: every copy is rejected with its reason and the fused output is still
// exactly the offline one.
TEST(FleetEndToEndTest, CorruptedReplaysAreRejectedAndChangeNothing) {
  const fs::path d = TempDir("rogue");
  const std::string suffix = "_q" + std::to_string(::getpid());
  auto transport = CreateTransport(Vendor::kCyclone);
  ASSERT_TRUE(transport.ok());
  QosProfile rq = SensorStreamQos();
  rq.history_depth = 64;
  auto reader = (*transport)->CreateReader(TopicKind::kFeatureFrame, "v2v_features" + suffix, rq);
  auto writer = (*transport)->CreateWriter(TopicKind::kFeatureFrame, "v2v_features" + suffix, SensorStreamQos());
  ASSERT_TRUE(reader.ok() && writer.ok());
  const std::vector<std::pair<std::string, std::function<void(FeatureFrame&)>>> corruptions = {
      {"too_large", [](FeatureFrame& f) { f.bitstream.assign(5u << 20, 1); }},
      {"empty_payload", [](FeatureFrame& f) { f.bitstream.clear(); }},
      {"bad_version", [](FeatureFrame& f) { f.header.version_major = 7; }},
      {"unknown_codec", [](FeatureFrame& f) { f.codec_id = 99; }},
      {"bad_shape", [](FeatureFrame& f) { f.height = 0; }},
      {"bad_crc", [](FeatureFrame& f) { f.bitstream[f.bitstream.size() / 2] ^= 0x40; }},
      {"non_finite_pose", [](FeatureFrame& f) { f.header.pose.qx = NAN; }},
      {"pose_out_of_bounds", [](FeatureFrame& f) { f.header.pose.x = 1e12; }},
      {"from_future", [](FeatureFrame& f) { f.header.sweep_start_ns += 10'000'000'000LL; }},
      {"too_old", [](FeatureFrame& f) { f.header.sweep_start_ns -= 10'000'000'000LL; }},
      {"unknown_sender", [](FeatureFrame& f) { f.header.sender_id = 4242; }},
  };
  std::atomic<bool> stop{false};
  std::atomic<int> replayed{0};
  std::thread rogue([&] {
    std::vector<Received> got;
    std::set<std::pair<uint32_t, uint64_t>> seen;  // the original always arrives before our copies of it
    while (!stop.load()) {
      (*reader)->WaitForData(50'000'000);
      got.clear();
      if (!(*reader)->Take(&got, 64).ok()) continue;
      for (const Received& r : got) {
        const auto* f = std::get_if<FeatureFrame>(&r.message);
        if (!f || !seen.insert({f->header.sender_id, f->header.seq}).second) continue;
        for (const auto& [name, corrupt] : corruptions) {
          FeatureFrame copy = *f;
          corrupt(copy);
          (void)(*writer)->Publish(copy);
        }
        ++replayed;
      }
    }
  });
  const auto run = V2v(VerifiedFleetArgs(d, suffix));
  stop.store(true);
  rogue.join();
  ASSERT_EQ(run.code, 0) << run.output;
  ASSERT_GT(replayed.load(), 0) << "the rogue heard the fleet";
  const nlohmann::json r = ReadJson(d / "report.json");
  ExpectConsistentAndScored(r);
  for (const auto& [name, corrupt] : corruptions)
    EXPECT_GE(r["totals"]["rejected"].value(name, 0), 1) << name;
  fs::remove_all(d);
}

}  // namespace
}  // namespace v2v::runtime
