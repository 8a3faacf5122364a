// The output network at int8 (perception/int8_head.h): calibrated on the float32 head's own
// activations it stays within quantisation error of float32, observing changes nothing,
// training never runs it, and a calibration file that is stale or malformed is a clear
// error, never a crash.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "perception/int8_head.h"
#include "perception/pnp_net.h"

namespace v2v::perception {
namespace {

namespace fs = std::filesystem;

// A head whose BatchNorms hold non-trivial statistics (so folding them matters).
OutputNetwork TestHead() {
  torch::manual_seed(11);
  OutputNetwork head(NetConfig{8, 16});
  torch::NoGradGuard g;
  for (const auto& m : head->modules())
    if (auto* bn = dynamic_cast<torch::nn::BatchNorm2dImpl*>(m.get())) {
      bn->running_mean.uniform_(-0.3, 0.3);
      bn->running_var.uniform_(0.5, 2.0);
      bn->weight.uniform_(0.5, 1.5);
      bn->bias.uniform_(-0.2, 0.2);
    }
  head->eval();
  return head;
}

// z as a fused z looks: mostly positive, some negative cells.
torch::Tensor Z(int seed) {
  torch::manual_seed(seed);
  return torch::relu(torch::randn({1, 16, 24, 40})) - 0.1 * torch::rand({1, 16, 24, 40});
}

torch::Tensor Outputs(OutputNetwork& head, const torch::Tensor& z) {
  const HeadOutput o = head->forward(z);
  return torch::cat({o.score_logits, o.box, o.forecast}, 1);
}

Int8Calibration Calibrate(OutputNetwork& head) {
  auto observer = std::make_shared<Int8Observer>();
  head->observer = observer;
  torch::NoGradGuard g;
  for (int s = 0; s < 4; ++s) Outputs(head, Z(100 + s));
  head->observer = nullptr;
  return observer->Ranges();
}

TEST(Int8HeadTest, CalibrationPathSitsBesideTheWeights) {
  EXPECT_EQ(Int8CalibrationPath("deploy/models/delay/model.pt"), "deploy/models/delay/model.int8.json");
  EXPECT_EQ(Int8CalibrationPath("a.b/model"), "a.b/model.int8.json");
}

TEST(Int8HeadTest, ObservingChangesNothingAndRecordsEveryBlock) {
  OutputNetwork head = TestHead();
  torch::NoGradGuard g;
  const torch::Tensor plain = Outputs(head, Z(1));
  head->observer = std::make_shared<Int8Observer>();
  EXPECT_TRUE(torch::equal(Outputs(head, Z(1)), plain));
  const Int8Calibration c = head->observer->Ranges();
  ASSERT_EQ(c.blocks.size(), head->blocks->size());
  EXPECT_EQ(c.frames, 1);
  EXPECT_LT(c.blocks[0].in.lo, 0.0f);  // z has negative cells
  for (size_t i = 0; i < c.blocks.size(); ++i) {
    EXPECT_EQ(c.blocks[i].branches.lo, 0.0f);  // after ReLU
    EXPECT_GT(c.blocks[i].out.hi, 0.0f);
    if (i > 0) {
      EXPECT_EQ(c.blocks[i].in.hi, c.blocks[i - 1].out.hi);  // a block's input is the one before's output
    }
  }
}

TEST(Int8HeadTest, Int8IsWithinQuantisationErrorOfFloat32) {
  OutputNetwork head = TestHead();
  const Int8Calibration c = Calibrate(head);
  StatusOr<std::shared_ptr<const Int8Blocks>> q = Int8Blocks::Make(*head, c);
  ASSERT_TRUE(q.ok()) << q.status().message();
  torch::NoGradGuard g;
  const torch::Tensor z = Z(7);  // not one of the calibration inputs
  const torch::Tensor fp32 = Outputs(head, z);
  head->int8 = *q;
  const torch::Tensor int8 = Outputs(head, z);
  head->int8 = nullptr;
  const double range = (fp32.max() - fp32.min()).item<double>();
  const double mean_err = (int8 - fp32).abs().mean().item<double>();
  const double max_err = (int8 - fp32).abs().max().item<double>();
  EXPECT_GT(mean_err, 0.0);  // it really ran quantised
  EXPECT_LT(mean_err, 0.01 * range) << "range " << range;
  EXPECT_LT(max_err, 0.1 * range) << "range " << range;
  // Deterministic: the same input gives the same bits.
  head->int8 = *q;
  EXPECT_TRUE(torch::equal(Outputs(head, z), int8));
}

TEST(Int8HeadTest, TrainingAndAutogradStayFloat) {
  OutputNetwork head = TestHead();
  const Int8Calibration c = Calibrate(head);
  head->int8 = *Int8Blocks::Make(*head, c);
  const torch::Tensor z = Z(3);
  torch::Tensor with_grad = Outputs(head, z);  // autograd on: the float blocks
  EXPECT_TRUE(with_grad.requires_grad());
  head->int8 = nullptr;
  torch::Tensor float_grad = Outputs(head, z);
  EXPECT_TRUE(torch::equal(with_grad.detach(), float_grad.detach()));
}

TEST(Int8HeadTest, CalibrationFilesRoundTripAndStaleOrMalformedOnesAreErrors) {
  const fs::path dir = fs::temp_directory_path() / ("int8_head_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string weights = (dir / "model.pt").string();
  ASSERT_TRUE(WriteFileAtomically(weights, "weights v1").ok());
  OutputNetwork head = TestHead();
  Int8Calibration c = Calibrate(head);
  c.weights = weights;
  c.weights_crc32c = *FileCrc32c(weights);
  c.measured_with = "test";
  const std::string path = Int8CalibrationPath(weights);
  ASSERT_TRUE(SaveInt8Calibration(c, path).ok());
  StatusOr<Int8Calibration> back = LoadInt8Calibration(path, weights);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->blocks.size(), c.blocks.size());
  EXPECT_EQ(back->blocks[2].project.hi, c.blocks[2].project.hi);
  EXPECT_EQ(back->frames, c.frames);

  ASSERT_TRUE(WriteFileAtomically(weights, "weights v2").ok());  // retrained: stale
  StatusOr<Int8Calibration> stale = LoadInt8Calibration(path, weights);
  ASSERT_FALSE(stale.ok());
  EXPECT_NE(stale.status().message().find("CRC"), std::string::npos);

  for (const std::string& bad : {std::string("{"), std::string("[]"), std::string("{\"format\": \"v2v int8 calibration 1\"}"),
                                 std::string("{\"format\": \"v2v int8 calibration 1\", \"weights_crc32c\": 1, \"blocks\": "
                                             "[{\"in\": [1, -1], \"branches\": [0, 1], \"project\": [0, 1], \"out\": [0, 1]}]}"),
                                 std::string("{\"format\": 3, \"weights_crc32c\": 1, \"blocks\": []}"),
                                 std::string("{\"format\": \"v2v int8 calibration 1\", \"weights_crc32c\": 1, \"frames\": \"x\", "
                                             "\"weights\": 7, \"blocks\": [{\"in\": \"wide\"}]}")}) {
    ASSERT_TRUE(WriteFileAtomically(path, bad).ok());
    EXPECT_FALSE(LoadInt8Calibration(path, weights).ok()) << bad;
  }
  EXPECT_EQ(LoadInt8Calibration((dir / "none.json").string(), weights).status().code(), StatusCode::kNotFound);
  // A calibration of another network shape is refused when the blocks are made.
  c.blocks.pop_back();
  EXPECT_FALSE(Int8Blocks::Make(*head, c).ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace v2v::perception
