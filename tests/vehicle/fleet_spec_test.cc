// The fleet spec (vehicle/fleet_spec.h): what a run writes to OUT/fleet.json reads back
// unchanged, and a bad file is refused with the key it got wrong.
#include "vehicle/fleet_spec.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "core/setting_json.h"
#include "vehicle/node_settings.h"

namespace v2v::vehicle {
namespace {

FleetSpec Unusual() {
  FleetSpec f;
  f.config = "deploy/configs/fine.json";
  f.pipeline.method = "output";
  f.pipeline.options.output_min_score = 0.4;
  f.link.rate_mbps = 6;
  f.seed = 300123;
  f.sdvs = 7;
  f.first_frame = 12;
  f.frames = 30;
  f.time_scale = 0.08;
  f.startup_s = 9.5;
  f.dds = "mixed";
  f.score = false;
  f.stalls = {"1:2.5:1"};
  f.kills = {"0:3", "2:4"};
  f.out = "out/x";
  f.node_binary = "/usr/bin/v2v";  // the running process's, not the spec's
  return f;
}

TEST(FleetSpecTest, JsonRoundTripKeepsEverySetting) {
  const FleetSpec f = Unusual();
  auto back = FleetSpecFromJson(FleetSpecToJson(f));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(FleetSpecToJson(*back), FleetSpecToJson(f));
  EXPECT_EQ(back->kills, f.kills);
  EXPECT_EQ(back->stalls, f.stalls);
  EXPECT_FALSE(back->score);
  EXPECT_EQ(back->pipeline.method, "output");
  EXPECT_DOUBLE_EQ(back->link.rate_mbps, 6);
  EXPECT_EQ(back->node_binary, "") << "the binary is the process's own";
  const nlohmann::json j = nlohmann::json::parse(FleetSpecToJson(f));
  EXPECT_FALSE(j.contains("node_binary"));
  EXPECT_TRUE(j.contains("pipeline") && j.contains("link"));
}

TEST(FleetSpecTest, EveryKeyIsWrittenOnceAndEveryRangeIsChecked) {
  FleetSpec f;
  const nlohmann::json j = nlohmann::json::parse(FleetSpecToJson(f));
  std::set<std::string> keys;
  std::vector<Setting> settings = FleetSettings(f);
  for (const Setting& s : settings) {
    EXPECT_TRUE(keys.insert(s.key).second) << s.key;
    EXPECT_TRUE(j.contains(s.key)) << s.key;
  }
  EXPECT_EQ(j.size(), keys.size() + 2);
  ASSERT_TRUE(ValidateFleetSpec(f).ok());
  for (const char* bad : {R"({"sdvs": 0})", R"({"sdvs": 65})", R"({"frames": 0})", R"({"time_scale": 0.001})", R"({"startup_s": 0.1})",
                          R"({"pipeline": {"output_nms_iou": 1.5}})", R"({"link": {"window_ms": 50}})"}) {
    auto s = FleetSpecFromJson(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.status().message().find("must be in"), std::string::npos) << s.status();
  }
  EXPECT_TRUE(FleetSpecFromJson(R"({"startup_s": 0})").ok()) << "0: the default start-up time";
}

TEST(FleetSpecTest, BadFilesNameWhatIsWrong) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{", "not JSON"},
      {R"({"sdv": 3})", "unknown key sdv"},
      {R"({"link": {"rate": 3}})", "unknown key link.rate"},
      {R"({"kills": "0:3"})", "kills must be a list, each a string"},
      {R"({"kills": [0]})", "kills must be a list, each a string, got [0]"},
      {R"({"seed": -4})", "seed must be a non-negative integer (64 bits), got -4"},
      {R"({"dds": "zenoh"})", "dds must be one of cyclone, fastdds, mixed"},
      {R"({"pipeline": {"method": "v2vnet+zip"}})", "pipeline.method must be one of"},
      {R"({"secure_pki": "pki", "dds": "mixed"})", "--secure needs one vendor"},
      {R"({"secure_pki": "pki", "ros2_objects": true})", "--ros2-objects and --secure"},
  };
  for (const auto& [text, want] : cases) {
    auto s = FleetSpecFromJson(text);
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_NE(s.status().message().find(want), std::string::npos) << text << " -> " << s.status().message();
  }
}

}  // namespace
}  // namespace v2v::vehicle
