// The node spec (vehicle/node_spec.h): what the fleet writes a node reads back unchanged,
// and a bad spec file is refused with the key it got wrong.
#include "vehicle/node_spec.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <type_traits>
#include <variant>

#include "runtime/fleet/fleet_launcher.h"
#include "vehicle/fleet_run.h"
#include "vehicle/node_settings.h"

namespace v2v::vehicle {
namespace {

NodeSpec Unusual() {
  NodeSpec s;
  s.config = "deploy/configs/fine.json";
  s.pipeline.method = "output";
  s.pipeline.sync_triggers = true;
  s.pipeline.options.lidar_weights = "";
  s.pipeline.options.output_min_score = 0.37;
  s.pipeline.options.draco_bits = 14;
  s.link.link = "ideal";
  s.link.rate_mbps = 12.5;
  s.link.fragment_loss = 0.01;
  s.seed = 1234567890123ULL;
  s.id = 42;
  s.fleet = {42, 7, 9};
  s.first_frame = 30;
  s.frames = 12;
  s.epoch_ns = 1'800'000'000'123'456'789LL;
  s.time_scale = 0.25;
  s.dds = "fastdds";
  s.payload_bytes = 4096;
  s.ros2_objects = "/v2v/vehicle_42/objects";
  s.footprint_length_m = 5.1;
  return s;
}

TEST(NodeSpecTest, JsonRoundTripKeepsEveryField) {
  const NodeSpec s = Unusual();
  auto back = NodeSpecFromJson(NodeSpecToJson(s));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(NodeSpecToJson(*back), NodeSpecToJson(s));
  EXPECT_EQ(back->seed, s.seed);
  EXPECT_EQ(back->epoch_ns, s.epoch_ns);
  EXPECT_EQ(back->fleet, s.fleet);
  EXPECT_EQ(back->pipeline.options.lidar_weights, "");
  EXPECT_DOUBLE_EQ(back->pipeline.options.output_min_score, 0.37);
  EXPECT_DOUBLE_EQ(back->link.rate_mbps, 12.5);
  EXPECT_TRUE(back->pipeline.sync_triggers);
}

TEST(NodeSpecTest, MissingKeysKeepTheirDefaults) {
  auto s = NodeSpecFromJson(R"({"id": 3, "link": {"window_ms": 300}})");
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->id, 3u);
  EXPECT_DOUBLE_EQ(s->link.window_ms, 300);
  EXPECT_EQ(s->link.link, LinkSpec{}.link);
  EXPECT_EQ(s->pipeline.method, PipelineSpec{}.method);
  EXPECT_EQ(s->frames, NodeSpec{}.frames);
}

TEST(NodeSpecTest, BadSpecsNameWhatIsWrong) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"not json", "not JSON"},
      {"[1, 2]", "the spec must be an object"},
      {R"({"idd": 3})", "unknown key idd"},
      {R"({"pipeline": {"metod": "output"}})", "unknown key pipeline.metod"},
      {R"({"pipeline": {"link": {}}})", "unknown key pipeline.link"},
      {R"({"id": "three"})", "id must be a non-negative integer"},
      {R"({"id": -1})", "id must be a non-negative integer"},
      {R"({"id": 5000000000})", "id must be a non-negative integer (32 bits)"},
      {R"({"frames": 2.5})", "frames must be an integer"},
      {R"({"fleet": [1, "x"]})", "fleet must be a list, each a non-negative integer"},
      {R"({"link": 3})", "link must be an object"},
      {R"({"pipeline": {"method": "telepathy"}})", "pipeline.method must be one of"},
      {R"({"pipeline": {"draco_bits": 40}})", "pipeline.draco_bits must be in [1, 30]"},
      {R"({"frames": 0})", "frames must be at least 1"},
      {R"({"link": {"fragment_loss": 2}})", "link.fragment_loss must be in"},
      {R"({"dds": "zenoh"})", "dds must be"},
      {R"({"time_scale": 0})", "time_scale must be in"},
      {R"({"link": {"window_ms": 50}})", "link.window_ms must be in"},
      {R"({"cloud_topic": "no/leading/slash"})", "not a ROS 2 topic name"},
      {R"({"sensor": "recording"})", "needs a recording directory"},
      {R"({"sensor": "dds", "prerender": true})", "--prerender casts V2V-Sim's sweeps ahead: it needs --sensor sim"},
      {R"({"secure": "pki", "ros2_objects": "/objects"})", "--secure"},
  };
  for (const auto& [text, want] : cases) {
    auto s = NodeSpecFromJson(text);
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument) << text;
    EXPECT_NE(s.status().message().find(want), std::string::npos) << text << " -> " << s.status().message();
  }
}

// One list per group declares each setting (vehicle/node_settings.h): the file has exactly
// their keys, no key or flag is declared twice, every range is enforced and every "not set"
// value passes.
TEST(NodeSpecTest, EverySettingIsDeclaredOnceAndChecked) {
  NodeSpec s;
  const nlohmann::json written = nlohmann::json::parse(NodeSpecToJson(s));
  std::set<std::string> flags;
  const std::vector<std::pair<std::string, std::vector<Setting>>> groups = {
      {"", TopLevelSettings(s)}, {"pipeline", PipelineSettings(s.pipeline)}, {"link", LinkSettings(s.link)}};
  size_t top_level_keys = 0;
  for (const auto& [group, settings] : groups) {
    const nlohmann::json& obj = group.empty() ? written : written[group];
    std::set<std::string> keys;
    for (const Setting& setting : settings) {
      EXPECT_TRUE(keys.insert(setting.key).second) << "key declared twice: " << setting.key;
      EXPECT_TRUE(obj.contains(setting.key)) << setting.key;
      if (setting.flag != nullptr) {
        EXPECT_TRUE(flags.insert(setting.flag).second) << "flag declared twice: " << setting.flag;
      }
      EXPECT_FALSE(setting.help.empty()) << setting.key;
    }
    if (group.empty()) top_level_keys = keys.size();
    else EXPECT_EQ(obj.size(), keys.size()) << group;
  }
  EXPECT_EQ(written.size(), top_level_keys + 2) << "the top level holds its settings, pipeline and link";
  ASSERT_TRUE(ValidateNodeSpec(s).ok()) << ValidateNodeSpec(s);

  // Out of range by a little on either side is refused, naming the key; the "not set" value passes.
  for (const auto& [group, settings] : groups) {
    for (size_t i = 0; i < settings.size(); ++i) {
      if (settings[i].values != Setting::Values::kRange) continue;
      for (double v : {settings[i].lo - 1, settings[i].hi + 1}) {
        NodeSpec bad;
        std::vector<Setting> same = group.empty() ? TopLevelSettings(bad) : group == "pipeline" ? PipelineSettings(bad.pipeline) : LinkSettings(bad.link);
        const bool is_unsigned = std::holds_alternative<uint64_t*>(same[i].field) || std::holds_alternative<uint32_t*>(same[i].field);
        if (v < 0 && is_unsigned) continue;  // does not fit the field
        std::visit([v](auto* field) {
          using T = std::remove_pointer_t<decltype(field)>;
          if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) *field = static_cast<T>(v);
        }, same[i].field);
        const Status st = ValidateNodeSpec(bad);
        if (same[i].IsUnset()) {
          EXPECT_TRUE(st.ok()) << same[i].key << " = " << v << " means not set: " << st;
        } else {
          EXPECT_FALSE(st.ok()) << same[i].key << " = " << v;
          EXPECT_NE(st.message().find(same[i].key), std::string::npos) << st;
        }
      }
    }
  }
}

TEST(NodeSpecTest, ParsersOfTheCommandLine) {
  auto ids = ParseVehicleIds("4,,17,3");
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ(*ids, (std::vector<uint32_t>{4, 17, 3}));
  for (const char* bad : {"4,x", "4,-1", "4,1.5", "99999999999"}) EXPECT_FALSE(ParseVehicleIds(bad).ok()) << bad;
  auto fp = ParseFootprint("4.8x2.0");
  ASSERT_TRUE(fp.ok());
  EXPECT_DOUBLE_EQ(fp->first, 4.8);
  EXPECT_DOUBLE_EQ(fp->second, 2.0);
  for (const char* bad : {"4.8", "4.8x", "4.8x2.0x1", "0x2", "4.8*2.0", "200x2"}) EXPECT_FALSE(ParseFootprint(bad).ok()) << bad;
  EXPECT_EQ(Ros2TopicNameError("/perception/object_recognition/objects"), "");
  for (const char* bad : {"", "/", "a/b", "/a//b", "/a/", "/a/1b", "/a-b"}) EXPECT_NE(Ros2TopicNameError(bad), "") << bad;
}

TEST(NodeSpecTest, AFleetNodeGetsTheFleetsSettingsAndItsLaunch) {
  FleetSpec f;
  f.config = "c.json";
  f.pipeline.method = "lidar";
  f.pipeline.options.draco_bits = 16;
  f.link.window_ms = 250;
  f.seed = 99;
  f.first_frame = 5;
  f.frames = 20;
  f.time_scale = 0.5;
  f.dds_config = "/tmp/x.xml";
  f.topic_suffix = "_t1";
  runtime::NodeLaunch l;
  l.id = 8;
  l.fleet = {3, 8};
  l.vendor = "fastdds";
  l.epoch_unix_ns = 123;
  l.metrics_path = "out/node_8.jsonl";
  l.writer_registry_dir = "out/writers";
  l.mcap_path = "rec/vehicle_8.mcap";
  const NodeSpec s = FleetNodeSpec(f, l, "/abs/pki");
  EXPECT_EQ(s.config, "c.json");
  EXPECT_EQ(s.pipeline.method, "lidar");
  EXPECT_EQ(s.pipeline.options.draco_bits, 16);
  EXPECT_DOUBLE_EQ(s.link.window_ms, 250);
  EXPECT_EQ(s.seed, 99u);
  EXPECT_EQ(s.id, 8u);
  EXPECT_EQ(s.fleet, l.fleet);
  EXPECT_EQ(s.first_frame, 5);
  EXPECT_EQ(s.frames, 20);
  EXPECT_EQ(s.epoch_ns, 123);
  EXPECT_EQ(s.dds, "fastdds");
  EXPECT_EQ(s.dds_config, "/tmp/x.xml");
  EXPECT_EQ(s.metrics, l.metrics_path);
  EXPECT_EQ(s.writer_registry, l.writer_registry_dir);
  EXPECT_EQ(s.mcap, l.mcap_path);
  EXPECT_EQ(s.topic_suffix, "_t1");
  EXPECT_EQ(s.secure, "/abs/pki");
  EXPECT_TRUE(ValidateNodeSpec(s).ok()) << ValidateNodeSpec(s);
}

}  // namespace
}  // namespace v2v::vehicle
