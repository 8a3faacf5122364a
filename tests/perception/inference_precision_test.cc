// The dense convs' inference precision (core/inference_precision.h): bf16 stays within
// bfloat16 rounding of fp32 with the BatchNorms folded in, follows weight changes, and never
// touches training or autograd.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/inference_precision.h"
#include "perception/pnp_net.h"
#include "tensor/onednn_conv.h"

namespace v2v::perception {
namespace {

TEST(InferencePrecisionTest, ResolvesEveryName) {
  EXPECT_EQ(*ResolvePrecision("fp32"), Precision::kFloat32);
  EXPECT_EQ(*ResolvePrecision("auto"), CpuHasNativeBf16() ? Precision::kBFloat16 : Precision::kFloat32);
  const StatusOr<Precision> bf16 = ResolvePrecision("bf16");
  EXPECT_EQ(bf16.ok(), CpuHasNativeBf16());
  if (!bf16.ok()) {
    EXPECT_NE(bf16.status().message().find("AVX512_BF16"), std::string::npos);
  }
  EXPECT_EQ(*ResolvePrecision("int8"), Precision::kInt8);
  EXPECT_STREQ(PrecisionName(Precision::kInt8), "int8");
  EXPECT_EQ(FloatPart(Precision::kInt8), CpuHasNativeBf16() ? Precision::kBFloat16 : Precision::kFloat32);
  EXPECT_EQ(FloatPart(Precision::kFloat32), Precision::kFloat32);
  const StatusOr<Precision> bad = ResolvePrecision("fp16");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("fp32, bf16, int8 or auto"), std::string::npos);
  EXPECT_STREQ(PrecisionName(Precision::kBFloat16), "bf16");
  EXPECT_STREQ(PrecisionName(Precision::kFloat32), "fp32");
}

// A small network whose BatchNorms hold non-trivial statistics (so folding them matters).
PnpNet TestNet() {
  torch::manual_seed(3);
  PnpNet net(NetConfig{8, 16});
  torch::NoGradGuard g;
  for (const auto& m : net->modules())
    if (auto* bn = dynamic_cast<torch::nn::BatchNorm2dImpl*>(m.get())) {
      bn->running_mean.uniform_(-0.5, 0.5);
      bn->running_var.uniform_(0.5, 2.0);
      bn->weight.uniform_(0.5, 1.5);
      bn->bias.uniform_(-0.2, 0.2);
    }
  net->backbone->sparse_first_layer = false;  // every conv dense: all of them switch
  net->eval();
  return net;
}

torch::Tensor Input() {
  torch::manual_seed(5);
  return (torch::rand({1, 8, 32, 48}) < 0.2).to(torch::kFloat32);
}

torch::Tensor Outputs(PnpNet& net, const torch::Tensor& x) {
  const HeadOutput o = net->forward(x);
  return torch::cat({o.score_logits, o.box, o.forecast}, 1);
}

TEST(InferencePrecisionTest, Bf16IsWithinRoundingOfFp32) {
  if (!CpuHasNativeBf16()) GTEST_SKIP() << "no AVX512_BF16 on this CPU";
  PnpNet net = TestNet();
  const torch::Tensor x = Input();
  torch::NoGradGuard g;
  const torch::Tensor fp32 = Outputs(net, x);
  SetConvPrecision(*net, Precision::kBFloat16);
  const torch::Tensor bf16 = Outputs(net, x);
  const double scale = fp32.abs().max().item<double>();
  const double err = (bf16 - fp32).abs().max().item<double>();
  EXPECT_GT(err, 0) << "bf16 set but the convs ran fp32";
  EXPECT_LT(err, 0.05 * scale) << "bf16 is further from fp32 than bfloat16 rounding explains";
  SetConvPrecision(*net, Precision::kFloat32);
  EXPECT_TRUE(torch::equal(Outputs(net, x), fp32)) << "back to fp32 is the fp32 path again";
}

// The converted weights are rebuilt when the module's change (a load, an optimizer step).
TEST(InferencePrecisionTest, Bf16FollowsWeightChanges) {
  if (!CpuHasNativeBf16()) GTEST_SKIP() << "no AVX512_BF16 on this CPU";
  PnpNet net = TestNet();
  const torch::Tensor x = Input();
  torch::NoGradGuard g;
  const torch::Tensor fp32_before = Outputs(net, x);
  SetConvPrecision(*net, Precision::kBFloat16);
  const torch::Tensor before = Outputs(net, x);
  net->head->blocks->ptr(0)->as<InceptionBlockImpl>()->b3->conv->weight.mul_(-3);
  net->backbone->c2->bn->running_var.mul_(0.1);
  const torch::Tensor after = Outputs(net, x);
  SetConvPrecision(*net, Precision::kFloat32);
  const torch::Tensor fp32_after = Outputs(net, x);
  // Stale weights would leave `after` at `before`: as far from fp32_after as the change is.
  const double change = (fp32_after - fp32_before).abs().max().item<double>();
  EXPECT_GT((before - fp32_before).abs().max().item<double>(), 0) << "bf16 set but the convs ran fp32";
  EXPECT_LT((after - fp32_after).abs().max().item<double>(), 0.2 * change) << "stale bf16 weights";
}

// Training and autograd run fp32 whatever is set: the same bits as a fp32 network.
TEST(InferencePrecisionTest, TrainingAndAutogradStayFp32) {
  PnpNet net = TestNet();
  PnpNet ref = TestNet();
  const torch::Tensor x = Input();
  SetConvPrecision(*net, Precision::kBFloat16);
  EXPECT_TRUE(torch::equal(Outputs(net, x), Outputs(ref, x))) << "eval mode under autograd";
  net->train();
  ref->train();
  EXPECT_TRUE(torch::equal(Outputs(net, x), Outputs(ref, x))) << "training mode";
}

// The bf16 path is only taken where it can run: a conv with a string padding ("same") and a
// non-float32 input stay on the module's own forward instead of throwing.
TEST(InferencePrecisionTest, Bf16RunsOnlyWhereItCan) {
  torch::NoGradGuard no_grad;
  torch::nn::Conv2d numeric(torch::nn::Conv2dOptions(4, 4, 3).padding(1));
  torch::nn::Conv2d same(torch::nn::Conv2dOptions(4, 4, 3).padding(torch::kSame));
  numeric->eval();
  same->eval();
  const torch::Tensor x = torch::randn({1, 4, 8, 8});
  EXPECT_TRUE(tensor::Bf16Conv::Runs(Precision::kBFloat16, *numeric, *numeric, x));
  EXPECT_FALSE(tensor::Bf16Conv::Runs(Precision::kFloat32, *numeric, *numeric, x));
  EXPECT_FALSE(tensor::Bf16Conv::Runs(Precision::kBFloat16, *same, *same, x));
  EXPECT_FALSE(tensor::Bf16Conv::Runs(Precision::kBFloat16, *numeric, *numeric, x.to(torch::kFloat64)));
  numeric->train();
  EXPECT_FALSE(tensor::Bf16Conv::Runs(Precision::kBFloat16, *numeric, *numeric, x));
}

}  // namespace
}  // namespace v2v::perception
