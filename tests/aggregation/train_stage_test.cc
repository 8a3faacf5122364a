// `v2v train`'s shared options over each stage's defaults, and the errors before any work.
#include "aggregation/train/train_stage.h"

#include <gtest/gtest.h>

namespace v2v::aggregation {
namespace {

TEST(TrainStageTest, SharedOptionsOverrideOnlyWhenGiven) {
  TrainStageRequest r;
  r.stage = "codec";
  r.threads = 3;
  r.time_budget_s = 60;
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
  EXPECT_EQ(FusionOptionsOf(r).init, "deploy/models/box_beta3/model.pt");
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
}

}  // namespace
}  // namespace v2v::aggregation
