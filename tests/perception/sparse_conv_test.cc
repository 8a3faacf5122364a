// The backbone's sparse first convolution against torch's dense one.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "perception/pnp_net.h"
#include "perception/sparse_conv.h"

namespace v2v::perception {
namespace {

// A BEV-like input: `density` of the cells non-zero, mostly 1.0, a few other values
// (negative, fractional, -0.0 which must count as zero).
torch::Tensor SparseInput(int n, int c, int h, int w, double density, uint64_t seed) {
  torch::manual_seed(seed);
  torch::Tensor keep = torch::rand({n, c, h, w}) < density;
  torch::Tensor v = torch::where(torch::rand({n, c, h, w}) < 0.9, torch::ones({n, c, h, w}), torch::randn({n, c, h, w}));
  torch::Tensor x = torch::where(keep, v, torch::zeros({n, c, h, w}));
  x.index_put_({0, 0, 0, 0}, -0.0);
  return x;
}

void ExpectSameAsDense(int c_in, int c_out, int stride, int h, int w, double density) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(7);
  torch::nn::Conv2d conv(torch::nn::Conv2dOptions(c_in, c_out, 3).stride(stride).padding(1).bias(false));
  const torch::Tensor x = SparseInput(2, c_in, h, w, density, 11);
  const torch::Tensor dense = conv->forward(x);
  SparseConvShape s{c_in, h, w, c_out, stride, 1};
  ASSERT_EQ(dense.size(2), s.OutHeight());
  ASSERT_EQ(dense.size(3), s.OutWidth());
  torch::Tensor out = torch::empty_like(dense);
  std::vector<float> scratch(static_cast<size_t>(s.OutHeight()) * s.OutWidth() * c_out);
  const torch::Tensor wt = conv->weight.contiguous();
  size_t nonzero = 0;
  for (int n = 0; n < 2; ++n)
    nonzero += SparseConv3x3(s, x[n].contiguous().data_ptr<float>(), wt.data_ptr<float>(), out[n].data_ptr<float>(), scratch.data());
  EXPECT_EQ(static_cast<int64_t>(nonzero), (x != 0).sum().item<int64_t>());
  EXPECT_LT((out - dense).abs().max().item<double>(), 1e-5) << "stride " << stride << " " << h << "x" << w;
}

TEST(SparseConvTest, MatchesDenseConvolution) {
  for (int stride : {1, 2}) {
    ExpectSameAsDense(5, 8, stride, 17, 13, 0.05);  // odd sizes: border cells on every side
    ExpectSameAsDense(5, 8, stride, 16, 24, 0.05);  // widths that are and are not multiples of 8
    ExpectSameAsDense(3, 4, stride, 9, 7, 1.0);     // fully dense input still exact
    ExpectSameAsDense(3, 4, stride, 9, 7, 0.0);     // empty input gives zeros
  }
}

TEST(SparseConvTest, BackboneGivesTheSameZEitherWay) {
  torch::manual_seed(3);
  LidarBackbone net(NetConfig{16, 24});
  net->eval();
  // Non-trivial BatchNorm statistics, as in trained weights.
  torch::NoGradGuard no_grad;
  for (auto& b : net->named_buffers()) {
    if (b.key().find("running_var") != std::string::npos) b.value().uniform_(0.5, 1.5);
    if (b.key().find("running_mean") != std::string::npos) b.value().uniform_(-0.1, 0.1);
  }
  const torch::Tensor x = SparseInput(1, 16, 64, 40, 0.03, 5);
  net->sparse_first_layer = false;
  const torch::Tensor dense = net->forward(x);
  net->sparse_first_layer = true;
  const torch::Tensor sparse = net->forward(x);
  ASSERT_EQ(dense.sizes(), sparse.sizes());
  EXPECT_LT((dense - sparse).abs().max().item<double>(), 1e-4);
  EXPECT_GT(dense.abs().max().item<double>(), 0.0);
}

TEST(SparseConvTest, TrainingKeepsAutograd) {
  LidarBackbone net(NetConfig{4, 8});
  const torch::Tensor x = SparseInput(1, 4, 16, 16, 0.1, 9);
  net->forward(x).sum().backward();
  ASSERT_TRUE(net->c1->conv->weight.grad().defined());
  EXPECT_GT(net->c1->conv->weight.grad().abs().sum().item<double>(), 0.0);
}

}  // namespace
}  // namespace v2v::perception
