#include "sim/sim_config.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace v2v::sim {
namespace {

TEST(SimConfigTest, DefaultsAreValid) { EXPECT_TRUE(Validate(SimConfig()).ok()); }

TEST(SimConfigTest, ShippedDefaultConfigEqualsBuiltInDefaults) {
  auto c = LoadSimConfig(std::string(V2V_SOURCE_DIR) + "/deploy/configs/default.json");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(SimConfigToJsonText(*c), SimConfigToJsonText(SimConfig()));
}

TEST(SimConfigTest, RoundTripsThroughJson) {
  SimConfig c;
  c.lidar.beams = 32;
  c.traffic.green_s = 11.5;
  c.dataset.test.first_seed = 42;
  auto back = SimConfigFromJsonText(SimConfigToJsonText(c));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->lidar.beams, 32);
  EXPECT_EQ(back->traffic.green_s, 11.5);
  EXPECT_EQ(back->dataset.test.first_seed, 42u);
}

TEST(SimConfigTest, OutOfRangeValueNamesTheKey) {
  auto c = SimConfigFromJsonText(R"({"sim": {"lidar": {"beams": 0}}})");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(c.status().message(), "sim.lidar.beams must be in [1, 256], got 0");
}

TEST(SimConfigTest, UnknownKeyTypoIsAnError) {
  auto c = SimConfigFromJsonText(R"({"sim": {"lidar": {"beam": 32}}})");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().message(), "config: unknown key sim.lidar.beam");
  EXPECT_EQ(SimConfigFromJsonText(R"({"sim": {"lidr": {}}})").status().message(), "config: unknown key sim.lidr");
  EXPECT_EQ(SimConfigFromJsonText(R"({"sim": {"dataset": {"tset": {}}}})").status().message(),
            "config: unknown key sim.dataset.tset");
  EXPECT_EQ(SimConfigFromJsonText(R"({"sim": {"dataset": {"val": 3}}})").status().message(), "config: sim.dataset.val must be an object");
  EXPECT_EQ(SimConfigFromJsonText(R"({"sim": []})").status().message(), "config: sim must be an object");
}

TEST(SimConfigTest, WrittenConfigHasEverySectionInFileOrder) {
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(SimConfigToJsonText(SimConfig()));
  std::vector<std::string> sections;
  for (auto& [key, value] : j["sim"].items()) sections.push_back(key);
  EXPECT_EQ(sections, (std::vector<std::string>{"city", "traffic", "snippet", "lidar", "sdv", "dataset"}));
  EXPECT_EQ(j["sim"]["dataset"]["test2"]["first_seed"], 400000);
  EXPECT_EQ(j["sim"]["dataset"]["frame_stride"], 10);
  EXPECT_EQ(j["sim"]["lidar"].size(), 11u);
}

TEST(SimConfigTest, WrongTypesAndMalformedJson) {
  EXPECT_EQ(SimConfigFromJsonText(R"({"sim": {"lidar": {"beams": "many"}}})").status().message(),
            "config: sim.lidar.beams must be an integer (32 bits), got \"many\"");
  EXPECT_EQ(SimConfigFromJsonText(R"({"sim": {"lidar": {"rolling_shutter": 1}}})").status().message(),
            "config: sim.lidar.rolling_shutter must be true or false, got 1");
  EXPECT_EQ(SimConfigFromJsonText("{not json").status().message(), "config is not valid JSON");
  EXPECT_EQ(SimConfigFromJsonText(R"({"sim": {"dataset": {"test": {"first_seed": -3}}}})").status().message(),
            "config: sim.dataset.test.first_seed must be a non-negative integer (64 bits), got -3");
}

TEST(SimConfigTest, CrossFieldChecks) {
  EXPECT_FALSE(SimConfigFromJsonText(R"({"sim": {"lidar": {"fov_down_deg": 5, "fov_up_deg": 3}}})").ok());
  EXPECT_FALSE(SimConfigFromJsonText(R"({"sim": {"city": {"block_size_m": 60, "corner_radius_m": 10}}})").ok());
}

TEST(SimConfigTest, MissingFileIsNotFound) {
  EXPECT_EQ(LoadSimConfig("/nonexistent/config.json").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace v2v::sim
