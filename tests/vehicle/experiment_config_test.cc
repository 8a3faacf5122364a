// The experiment config every command and node reads: defaults, the shipped file, and a bad
// file refused with its name before any work.
#include "vehicle/experiment_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "core/atomic_file.h"

namespace v2v::vehicle {
namespace {

TEST(ExperimentConfigTest, DefaultsEqualTheShippedFileAndBadFilesNameThemselves) {
  auto builtin = LoadExperimentConfig("");
  ASSERT_TRUE(builtin.ok());
  const std::string shipped = std::string(V2V_SOURCE_DIR) + "/deploy/configs/default.json";
  auto file = LoadExperimentConfig(shipped);
  ASSERT_TRUE(file.ok()) << file.status();
  EXPECT_EQ(file->grid.past_sweeps, builtin->grid.past_sweeps);
  EXPECT_EQ(file->sim.NumFrames(), builtin->sim.NumFrames());
  EXPECT_NE(LoadExperimentConfig("/nonexistent/config.json").status().message().find("/nonexistent/config.json"), std::string::npos);
  // More past sweeps than the first dataset frame has: refused, naming the file and the keys.
  auto text = ReadFile(shipped);
  ASSERT_TRUE(text.ok());
  const std::string bad = ::testing::TempDir() + "/experiment_config_bad.json";
  std::ofstream(bad) << std::regex_replace(*text, std::regex("\"past_sweeps\": 5"), "\"past_sweeps\": 9");
  auto refused = LoadExperimentConfig(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find(bad), std::string::npos) << refused.status();
  EXPECT_NE(refused.status().message().find("past_sweeps"), std::string::npos) << refused.status();
}

// `v2v sim config`'s output is a config file that loads back to the same config.
TEST(ExperimentConfigTest, TheResolvedConfigLoadsBackUnchanged) {
  auto shipped = LoadExperimentConfig(std::string(V2V_SOURCE_DIR) + "/deploy/configs/default.json");
  ASSERT_TRUE(shipped.ok());
  const std::string path = ::testing::TempDir() + "/experiment_config_resolved.json";
  std::ofstream(path) << ExperimentConfigToJson(*shipped);
  auto back = LoadExperimentConfig(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(ExperimentConfigToJson(*back), ExperimentConfigToJson(*shipped));
  EXPECT_NE(ExperimentConfigToJson(*back).find("\"perception\""), std::string::npos);
}

}  // namespace
}  // namespace v2v::vehicle
