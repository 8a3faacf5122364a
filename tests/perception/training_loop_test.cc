// The loop every training stage shares, on a one-parameter model: the cosine rate from each
// group's base, the stops (steps, budget, steps this run), the log lines, the checkpoints.
#include "perception/train/training_loop.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace v2v::perception {
namespace {

struct Fixture {
  torch::Tensor w = torch::ones({1}, torch::requires_grad());
  torch::optim::Adam opt{std::vector<torch::Tensor>{w}, torch::optim::AdamOptions(0.1)};
  std::vector<double> rates;  // the rate each step ran at
  std::vector<int> checkpoints;

  StatusOr<TrainingLoopResult> Run(TrainingLoopOptions o, int start = 0) {
    return RunTrainingLoop(
        o, opt, start,
        [&](int, double scale) -> StatusOr<TrainingStep> {
          rates.push_back(opt.param_groups()[0].options().get_lr());
          opt.zero_grad();
          const torch::Tensor loss = (w * w).sum();
          loss.backward();
          opt.step();
          return TrainingStep{loss.item<double>(), {{"lr_scale", scale}}};
        },
        nullptr, [&](int step) {
          checkpoints.push_back(step);
          return Status::Ok();
        });
  }
};

TEST(TrainingLoopTest, CosineRatesLogLinesAndCheckpoints) {
  Fixture f;
  const std::string log = ::testing::TempDir() + "/training_loop_log.jsonl";
  std::filesystem::remove(log);
  TrainingLoopOptions o;
  o.steps = 25;
  o.batch = 4;
  o.checkpoint_every = 10;
  o.log_path = log;
  o.base_lr = GroupRates(f.opt);
  auto r = f.Run(o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->steps_done, 25);
  EXPECT_TRUE(r->finished);
  ASSERT_EQ(f.rates.size(), 25u);
  EXPECT_DOUBLE_EQ(f.rates[0], 0.1);
  EXPECT_NEAR(f.rates[24], 0.1 * (0.05 + 0.95 * 0.5 * (1 + std::cos(3.14159265358979 * 24 / 25))), 1e-12);
  for (size_t i = 1; i < f.rates.size(); ++i) EXPECT_LT(f.rates[i], f.rates[i - 1]);
  EXPECT_EQ(f.checkpoints, (std::vector<int>{10, 20}));
  std::ifstream in(log);
  std::vector<nlohmann::json> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1]["step"], 20);
  for (const char* key : {"loss", "loss_ema", "samples_per_s", "elapsed_s", "lr_scale"}) EXPECT_TRUE(lines[1].contains(key)) << key;
}

TEST(TrainingLoopTest, AResumedRunContinuesTheScheduleAndStopsWhereTold) {
  Fixture f;
  TrainingLoopOptions o;
  o.steps = 30;
  o.checkpoint_every = 100;
  o.base_lr = GroupRates(f.opt);
  o.max_steps_this_run = 4;
  auto r = f.Run(o, /*start=*/20);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->steps_done, 24);
  EXPECT_FALSE(r->finished);
  EXPECT_NEAR(f.rates[0], 0.1 * (0.05 + 0.95 * 0.5 * (1 + std::cos(3.14159265358979 * 20 / 30))), 1e-12) << "step 20's rate";
  EXPECT_TRUE(f.checkpoints.empty());
  o.max_steps_this_run = 0;
  o.time_budget_s = 1e-9;  // spent before the second step
  auto budget = f.Run(o);
  ASSERT_TRUE(budget.ok());
  EXPECT_LE(budget->steps_done, 1);
}

TEST(TrainingLoopTest, AStepErrorEndsTheLoopAndRatesMustMatchTheGroups) {
  Fixture f;
  TrainingLoopOptions o;
  o.steps = 10;
  o.base_lr = {};
  EXPECT_EQ(f.Run(o).status().code(), StatusCode::kInternal);
  o.base_lr = GroupRates(f.opt);
  o.checkpoint_every = 0;
  EXPECT_EQ(f.Run(o).status().code(), StatusCode::kInvalidArgument);
  o.checkpoint_every = 100;
  int calls = 0;
  auto r = RunTrainingLoop(
      o, f.opt, 0,
      [&](int, double) -> StatusOr<TrainingStep> {
        if (++calls == 3) return DataLossError("bad batch");
        return TrainingStep{1.0, {}};
      },
      nullptr, [](int) { return Status::Ok(); });
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(calls, 3);
}

}  // namespace
}  // namespace v2v::perception
