// The learned codec's checkerboard context (issue 28's "better context";
// compression/learned/hyperprior_net.h): a context at zero codes what the model without it
// codes, a non-zero one decodes what the network computes, both sides agree at any thread
// count, the sparse form keeps its budget, a receiver of the other kind refuses the message,
// and corrupt messages are errors, never crashes.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "compression/bitstream_container.h"
#include "compression/learned/codec_export.h"
#include "compression/learned/hyperprior_net.h"
#include "compression/learned/learned_codec.h"
#include "core/crc32c.h"
#include "tests/compression/blob_feature_map.h"

namespace v2v::compression {
namespace {

namespace fs = std::filesystem;

constexpr size_t kOnePacket = 1398;

// 4-cell blobs of one value per channel: the spatial structure a context model predicts.
FeatureMap BlobZ(uint64_t seed) { return BlobFeatureMap(seed, 64, 64, 48, BlobShape{4, 0.5f, 4.0f, true}); }

std::string TempModel(const std::string& name) {
  return (fs::temp_directory_path() / ("v2v_ctx_" + name + "_" + std::to_string(getpid()) + ".pt")).string();
}

// A fresh codec with the context (c_x scaled by `context_scale`; 0 leaves it at zero) and the
// same network without it, both exported and loaded as shipped ones are.
struct Pair {
  std::unique_ptr<LearnedCodec> with, without;
  HyperpriorNet net{nullptr};
};
Pair MakePair(double context_scale) {
  torch::manual_seed(11);
  HyperpriorConfig plain;
  HyperpriorNet base(plain);
  HyperpriorConfig ctx = plain;
  ctx.context = 1;
  HyperpriorNet net(ctx);
  {
    torch::NoGradGuard g;
    const auto mine = net->named_parameters();
    for (const auto& p : base->named_parameters()) mine[p.key()].copy_(p.value());
    if (context_scale != 0) {
      net->cx->weight.copy_(torch::randn_like(net->cx->weight) * context_scale);
      net->cx->bias.copy_(torch::randn_like(net->cx->bias) * context_scale);
    }
  }
  base->eval();
  net->eval();
  const std::string a = TempModel("with" + std::to_string(context_scale)), b = TempModel("without");
  EXPECT_TRUE(ExportLearnedCodec(net, a).ok());
  EXPECT_TRUE(ExportLearnedCodec(base, b).ok());
  Pair p;
  auto with = LoadLearnedCodec(a);
  auto without = LoadLearnedCodec(b);
  EXPECT_TRUE(with.ok()) << with.status();
  EXPECT_TRUE(without.ok()) << without.status();
  p.with = std::move(*with);
  p.without = std::move(*without);
  p.net = net;
  fs::remove(a);
  fs::remove(b);
  return p;
}

size_t Sections(const std::vector<uint8_t>& b) {
  auto v = ParseContainer(b.data(), b.size());
  return v.ok() ? v->sections.size() : 0;
}

double MaxAbsDiff(const FeatureMap& a, const FeatureMap& b) {
  double d = 0;
  for (size_t i = 0; i < a.data.size(); ++i) d = std::max(d, static_cast<double>(std::abs(a.data[i] - b.data[i])));
  return d;
}

TEST(CheckerboardContext, AtZeroItDecodesWhatTheModelWithoutItDecodes) {
  Pair p = MakePair(0);
  EXPECT_TRUE(p.with->shape().context);
  EXPECT_FALSE(p.without->shape().context);
  const FeatureMap z = BlobZ(1);
  p.with->SetByteBudget(60);  // below w's own stream: the shortest sparse message
  const size_t shortest = p.with->Encode(z)->size();
  p.with->SetByteBudget(0);
  const size_t half = (shortest + p.with->Encode(z)->size()) / 2;
  for (size_t budget : {size_t{0}, half}) {
    p.with->SetByteBudget(budget);
    p.without->SetByteBudget(budget);
    const auto a = *p.with->Encode(z);
    const auto b = *p.without->Encode(z);
    EXPECT_EQ(Sections(a), Sections(b) + 1) << "y in two streams: the anchors', then the rest's";
    const FeatureMap za = *p.with->Decode(a.data(), a.size());
    const FeatureMap zb = *p.without->Decode(b.data(), b.size());
    if (budget == 0) {
      EXPECT_EQ(MaxAbsDiff(za, zb), 0.0) << "a zero context predicts mean 0 and h_s's scale: the same symbols";
      EXPECT_NEAR(static_cast<double>(a.size()), static_cast<double>(b.size()), 24) << "one more stream's state and word";
    } else {
      EXPECT_LE(a.size(), budget);
    }
    // Each refuses the other's message instead of decoding garbage.
    EXPECT_FALSE(p.with->Decode(b.data(), b.size()).ok());
    EXPECT_FALSE(p.without->Decode(a.data(), a.size()).ok());
  }
}

TEST(CheckerboardContext, DecodesWhatTheNetworkComputes) {
  Pair p = MakePair(0.05);
  const FeatureMap z = BlobZ(2);
  const auto bytes = *p.with->Encode(z);
  const FeatureMap hat = *p.with->Decode(bytes.data(), bytes.size());
  torch::NoGradGuard g;
  const torch::Tensor zt = torch::from_blob(const_cast<float*>(z.data.data()), {1, z.channels, z.height, z.width});
  const torch::Tensor ref = p.net->forward(zt, /*training=*/false).z_hat.contiguous();
  const torch::Tensor mine = torch::from_blob(const_cast<float*>(hat.data.data()), ref.sizes());
  // torch's and the deterministic convolution may round a residual differently at .5: a few
  // elements, not the map.
  const double diff = (mine - ref).abs().mean().item<double>(), scale = ref.abs().mean().item<double>();
  EXPECT_LT(diff, 1e-3 * scale + 1e-6) << "mean |diff| " << diff << " of " << scale;
  // The context moved the symbols: a different message from the one at zero.
  Pair zero = MakePair(0);
  EXPECT_NE(bytes, *zero.with->Encode(z));
}

TEST(CheckerboardContext, SameBytesAndFeaturesAtAnyThreadCount) {
  Pair p = MakePair(0.05);
  const FeatureMap z = BlobZ(3);
  for (size_t budget : {size_t{0}, kOnePacket}) {
    p.with->SetByteBudget(budget);
    at::set_num_threads(1);
    const auto one = *p.with->Encode(z);
    const FeatureMap one_hat = *p.with->Decode(one.data(), one.size());
    at::set_num_threads(2);
    const auto two = *p.with->Encode(z);
    const FeatureMap two_hat = *p.with->Decode(one.data(), one.size());
    at::set_num_threads(1);
    EXPECT_EQ(one, two);
    EXPECT_EQ(MaxAbsDiff(one_hat, two_hat), 0.0);
  }
}

TEST(CheckerboardContext, SparseFormKeepsItsBudgetAndConvergesToTheDenseForm) {
  Pair p = MakePair(0.05);
  const FeatureMap z = BlobZ(4);
  const auto dense = *p.with->Encode(z);
  const FeatureMap dense_hat = *p.with->Decode(dense.data(), dense.size());
  p.with->SetByteBudget(60);  // below w's own stream (an untrained w is long): w and no cell
  const size_t shortest = p.with->Encode(z)->size();
  ASSERT_GT(dense.size(), shortest + 400);
  for (size_t budget : {shortest + (dense.size() - shortest) / 4, shortest + (dense.size() - shortest) / 2}) {
    p.with->SetByteBudget(budget);
    const auto b = *p.with->Encode(z);
    EXPECT_LE(b.size(), budget);
    EXPECT_GT(b.size(), budget * 8 / 10) << "the budget is used";
    EXPECT_EQ(Sections(b), 4u);
    ASSERT_TRUE(p.with->Decode(b.data(), b.size()).ok());
  }
  p.with->SetByteBudget(65535);
  const auto all = *p.with->Encode(z);
  EXPECT_EQ(MaxAbsDiff(*p.with->Decode(all.data(), all.size()), dense_hat), 0.0) << "every cell sent: the dense z_hat";
  EXPECT_LE(all.size(), p.with->MaxBytes(z.Shape()));
}

TEST(CheckerboardContext, CorruptMessagesAreErrorsOrFiniteMapsNeverCrashes) {
  Pair p = MakePair(0.05);
  const FeatureMap z = BlobZ(5);
  p.with->SetByteBudget(0);
  const size_t dense_size = p.with->Encode(z)->size();
  for (size_t budget : {size_t{0}, dense_size * 3 / 4}) {
    p.with->SetByteBudget(budget);
    const auto good = *p.with->Encode(z);
    for (size_t cut = 0; cut < good.size(); cut += 1 + good.size() / 20) EXPECT_FALSE(p.with->Decode(good.data(), cut).ok());
    std::mt19937 rng(7);
    int errors = 0;
    for (int k = 0; k < 40; ++k) {
      auto b = good;
      b[kContainerHeaderBytes + rng() % (b.size() - kContainerHeaderBytes)] ^= static_cast<uint8_t>(1u << (rng() % 8));
      const uint32_t pay = Crc32c(b.data() + kContainerHeaderBytes, b.size() - kContainerHeaderBytes);
      for (int i = 0; i < 4; ++i) b[44 + i] = static_cast<uint8_t>(pay >> (8 * i));
      auto r = p.with->Decode(b.data(), b.size());
      if (!r.ok()) {
        ++errors;
        continue;
      }
      for (float v : r->data) ASSERT_TRUE(std::isfinite(v));
    }
    EXPECT_GT(errors, 30);
  }
}

// Training's sparse form with the context: the kept cells' bits within what the budget leaves
// after w, the same w, fewer y bits than the dense form.
TEST(CheckerboardContext, TrainingKeepsTheBudget) {
  torch::manual_seed(4);
  HyperpriorConfig c;
  c.context = 1;
  HyperpriorNet net(c);
  {
    torch::NoGradGuard g;
    net->cx->weight.normal_(0, 0.05);
  }
  const torch::Tensor z = torch::rand({2, 64, 16, 16}) * 3;
  torch::manual_seed(5);
  const auto dense = net->forward(z, true);
  torch::manual_seed(5);
  const auto sparse = net->forward(z, true, 52 + 4 + 3 * 8 + 64.0 / 8 + 200);
  EXPECT_TRUE(torch::equal(dense.bits_w, sparse.bits_w));
  for (int n = 0; n < 2; ++n) {
    EXPECT_LT(sparse.bits_y[n].item<double>(), dense.bits_y[n].item<double>());
    // The kept cells were chosen on every anchor's context and coded on the kept ones': a
    // little slack for that.
    EXPECT_LE(sparse.bits_y[n].item<double>(), 1.25 * std::max(0.0, 200 * 8 - sparse.bits_w[n].item<double>()) + 1e-3);
  }
  EXPECT_EQ(sparse.z_hat.sizes(), z.sizes());
  // Gradients reach the context through the rate (the straight-through y_hat's mean cancels).
  dense.bits_y.sum().backward();
  EXPECT_GT(net->cx->weight.grad().abs().sum().item<double>(), 0);
}

}  // namespace
}  // namespace v2v::compression
