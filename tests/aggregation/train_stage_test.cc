// `v2v train`'s shared options over each stage's defaults, and the errors before any work.
#include "aggregation/train/train_stage.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "aggregation/train/train_settings.h"

namespace v2v::aggregation {
namespace {

TEST(TrainStageTest, SharedOptionsOverrideOnlyWhenGiven) {
  TrainStageRequest r;
  r.stage = "codec";
  r.threads = 3;
  r.time_budget_min = 1;
  const perception::CodecTrainOptions defaults;
  perception::CodecTrainOptions c = CodecOptionsOf(r);
  EXPECT_EQ(c.steps, defaults.steps);
  EXPECT_EQ(c.batch, defaults.batch);
  EXPECT_EQ(c.seed, defaults.seed);
  EXPECT_EQ(c.threads, 3);
  EXPECT_DOUBLE_EQ(c.time_budget_s, 60);
  EXPECT_EQ(c.out_dir, "deploy/models/codec");
  EXPECT_EQ(c.backbone_weights, "deploy/models/pretrain/model.pt");
  r.steps = 7, r.batch = 2, r.lr = 0.5, r.seed = 99, r.out_dir = "out/x", r.stop_after_steps = 3, r.resume = true;
  c = CodecOptionsOf(r);
  EXPECT_EQ(c.steps, 7);
  EXPECT_EQ(c.batch, 2);
  EXPECT_DOUBLE_EQ(c.lr, 0.5);
  EXPECT_EQ(c.seed, 99u);
  EXPECT_EQ(c.out_dir, "out/x");
  EXPECT_EQ(c.max_steps_this_run, 3);
  EXPECT_TRUE(c.resume);
}

TEST(TrainStageTest, FusionStagesStartFromTheShippedChainAndCheckpointOften) {
  TrainStageRequest r;
  r.stage = "joint";
  r.checkpoint_every = 100;
  r.fusion.rounds = 3;
  FusionTrainOptions f = FusionOptionsOf(r);
  EXPECT_EQ(f.stage, "joint");
  EXPECT_EQ(f.init, "deploy/models/v2vnet_long3/model.pt");
  EXPECT_EQ(f.checkpoint_every, 50);
  EXPECT_EQ(f.rounds, 3);
  EXPECT_EQ(f.steps, FusionTrainOptions{}.steps);
  r.stage = "delay";
  EXPECT_EQ(FusionOptionsOf(r).init, "deploy/models/sparse_aware/model.pt");
  r.stage = "v2vnet";
  EXPECT_EQ(FusionOptionsOf(r).init, "");
  r.init = "mine.pt";
  EXPECT_EQ(FusionOptionsOf(r).init, "mine.pt");
  r.stage = "pretrain";
  r.fusion.box_beta = 0.25;
  EXPECT_DOUBLE_EQ(PretrainOptionsOf(r).box_beta, 0.25);
  EXPECT_EQ(PretrainOptionsOf(r).init, "mine.pt");
}

TEST(TrainStageTest, MissingWeightsAndUnknownStagesFailBeforeAnyWork) {
  const sim::SimConfig c;
  const perception::BevGrid g;
  TrainStageRequest r;
  r.out_dir = ::testing::TempDir() + "/train_stage_never";
  r.stage = "codec";
  r.backbone = "/nonexistent/model.pt";
  auto s = RunTrainStage(c, g, r);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_NE(s.status().message().find("/nonexistent/model.pt"), std::string::npos);
  r.stage = "pretrain";
  r.init = "/nonexistent/init.pt";
  EXPECT_EQ(RunTrainStage(c, g, r).status().code(), StatusCode::kNotFound);
  r.stage = "telepathy";
  EXPECT_EQ(RunTrainStage(c, g, r).status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(r.out_dir + "/train_request.json"));
}

// Each setting of `v2v train` is declared once; a value out of range fails before any work,
// naming its key.
TEST(TrainStageTest, SettingsAreDeclaredOnceAndCheckedBeforeAnyWork) {
  TrainStageRequest r;
  std::set<std::string> keys, flags;
  for (const Setting& s : TrainStageSettings(r)) {
    EXPECT_TRUE(keys.insert(s.key).second) << s.key;
    EXPECT_TRUE(flags.insert(s.flag).second) << s.flag;
    EXPECT_FALSE(s.help.empty()) << s.key;
  }
  EXPECT_EQ(FirstSettingError(TrainStageSettings(r)), "") << "the defaults are valid";
  r.out_dir = ::testing::TempDir() + "/train_stage_bad_settings";
  r.fusion.box_beta = 0;
  auto s = RunTrainStage(sim::SimConfig{}, perception::BevGrid{}, r);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("box_beta must be in"), std::string::npos) << s.status();
  r.fusion.box_beta = 1;
  r.stage = "telepathy";
  EXPECT_NE(RunTrainStage(sim::SimConfig{}, perception::BevGrid{}, r).status().message().find("stage must be one of"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(r.out_dir));
}

// A run records every setting beside the weights it made.
TEST(TrainStageTest, ARunWritesItsRequestBesideTheWeights) {
  TrainStageRequest r;
  r.stage = "pretrain";
  r.out_dir = ::testing::TempDir() + "/train_stage_request";
  std::filesystem::remove_all(r.out_dir);
  r.steps = 1;
  r.batch = 1;
  r.threads = 1;
  r.fusion.box_beta = 0.5;
  auto s = RunTrainStage(sim::SimConfig{}, perception::BevGrid{}, r);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_TRUE(std::filesystem::exists(r.out_dir + "/model.pt"));
  std::ifstream in(r.out_dir + "/train_request.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.value("stage", ""), "pretrain");
  EXPECT_EQ(j.value("steps", 0), 1);
  EXPECT_DOUBLE_EQ(j.value("box_beta", 0.0), 0.5);
  EXPECT_EQ(j.size(), TrainStageSettings(r).size());
  std::filesystem::remove_all(r.out_dir);
}

}  // namespace
}  // namespace v2v::aggregation
