// The learned codec: the feature-codec battery on a freshly exported model, the deterministic
// hyper-synthesis against torch, cross-process / cross-thread decode determinism, and the
// shipped model reproducing its manifest's bytes on a fixed test frame.
#include <gtest/gtest.h>

#include <tuple>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "compression/learned/codec_export.h"
#include "compression/learned/hyper_synthesis.h"
#include "compression/learned/hyperprior_net.h"
#include "compression/learned/learned_codec.h"
#include "core/crc32c.h"
#include "core/inference_precision.h"
#include "perception/train/feature_maps.h"
#include "sim/sim_config.h"
#include "tests/compression/blob_feature_map.h"

namespace v2v::compression {
namespace {

namespace fs = std::filesystem;

FeatureMap SparseZ(uint64_t seed, int c = 64, int h = 100, int w = 40) { return BlobFeatureMap(seed, c, h, w); }

// A freshly initialised (untrained) codec, exported and loaded as a shipped one would be.
const std::string& FreshModel() {
  static const std::string path = [] {
    torch::manual_seed(3);
    HyperpriorNet net(HyperpriorConfig{});
    net->eval();
    const std::string p = (fs::temp_directory_path() / ("v2v_fresh_codec_" + std::to_string(getpid()) + ".pt")).string();
    EXPECT_TRUE(ExportLearnedCodec(net, p).ok());
    return p;
  }();
  return path;
}

std::vector<uint8_t> ReadAll(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void WriteAll(const std::string& p, const std::vector<uint8_t>& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}
std::vector<uint8_t> Bytes(const FeatureMap& m) {
  const auto* p = reinterpret_cast<const uint8_t*>(m.data.data());
  return {p, p + m.data.size() * sizeof(float)};
}

constexpr size_t kOnePacket = 1398;

// The fixed test frame's real z (deploy/models/codec/manifest.json) and the shipped codec of
// that backbone.
const FeatureMap& FixedFrameZ() {
  static const FeatureMap z = [] {
    const nlohmann::json fixed = nlohmann::json::parse(std::ifstream(V2V_SOURCE_DIR "/deploy/models/codec/manifest.json")).at("fixed_frame");
    auto frames = perception::ComputeFeatureMaps(sim::SimConfig(), perception::BevGrid(), V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt",
                                                 sim::Split::kTest, 1, fixed.at("frame_stride").get<int>(), 1);
    EXPECT_TRUE(frames.ok()) << frames.status();
    return frames.ok() ? (*frames)[fixed.at("index").get<int>()].z : FeatureMap{};
  }();
  return z;
}

// Offsets of a sparse message's mask section (after w's) in the container.
size_t MaskOffset(const std::vector<uint8_t>& b) {
  const size_t w_len = b[28] | (b[29] << 8) | (b[30] << 16) | (static_cast<size_t>(b[31]) << 24);
  return kContainerHeaderBytes + w_len;
}
void ResealPayload(std::vector<uint8_t>& b) {
  const uint32_t pay = Crc32c(b.data() + kContainerHeaderBytes, b.size() - kContainerHeaderBytes);
  for (int i = 0; i < 4; ++i) b[44 + i] = static_cast<uint8_t>(pay >> (8 * i));
}
double MaxAbsDiff(const FeatureMap& a, const FeatureMap& b) {
  double d = 0;
  for (size_t i = 0; i < a.data.size(); ++i) d = std::max(d, static_cast<double>(std::abs(a.data[i] - b.data[i])));
  return d;
}
double SquaredError(const FeatureMap& a, const FeatureMap& b) {
  double e = 0;
  for (size_t i = 0; i < a.data.size(); ++i) e += (a.data[i] - b.data[i]) * (a.data[i] - b.data[i]);
  return e;
}

// The sparse form (issue 28): within its budget on a real z, the budget recorded, more budget
// a closer z_hat, every cell kept when the budget allows it (then z_hat is the dense form's,
// bit for bit), no cell when even w hardly fits, and the dense form back at budget 0.
TEST(LearnedSparse, FitsItsBudgetAndConvergesToTheDenseForm) {
  auto codec = LoadLearnedCodec(V2V_SOURCE_DIR "/deploy/models/codec/model.pt");
  ASSERT_TRUE(codec.ok()) << codec.status();
  const FeatureMap& z = FixedFrameZ();
  ASSERT_GT(z.Elements(), 0);
  const auto dense = *(*codec)->Encode(z);
  const FeatureMap dense_hat = *(*codec)->Decode(dense.data(), dense.size());
  ASSERT_GT(dense.size(), kOnePacket) << "the fixed frame should need the budget";
  const size_t cells = 50 * 20;
  double previous_error = -1;
  for (size_t budget : {size_t{900}, kOnePacket, size_t{65535}}) {
    (*codec)->SetByteBudget(budget);
    EXPECT_EQ((*codec)->id(), CodecId::kLearnedSparse);
    const auto bytes = *(*codec)->Encode(z);
    EXPECT_EQ(bytes, *(*codec)->Encode(z)) << "deterministic";
    EXPECT_LE(bytes.size(), budget);
    auto view = ParseContainer(bytes.data(), bytes.size());
    ASSERT_TRUE(view.ok());
    EXPECT_EQ(view->header.codec, CodecId::kLearnedSparse);
    ASSERT_EQ(view->sections.size(), 3u);
    const uint8_t* mask = view->sections[1];
    EXPECT_EQ(static_cast<size_t>(mask[0] | (mask[1] << 8)), budget) << "the container records the rate target";
    const size_t kept = mask[2] | (mask[3] << 8);
    const FeatureMap hat = *(*codec)->Decode(bytes.data(), bytes.size());
    ASSERT_EQ(hat.Shape(), z.Shape());
    const double error = SquaredError(hat, dense_hat);
    if (budget == 65535) {
      EXPECT_EQ(kept, cells);
      EXPECT_EQ(MaxAbsDiff(hat, dense_hat), 0.0) << "every cell sent: the dense form's z_hat";
      EXPECT_LT(bytes.size(), dense.size() + 16) << "an all-ones mask costs next to nothing";
    } else {
      EXPECT_GT(kept, 0u);
      EXPECT_LT(kept, cells);
      EXPECT_GT(bytes.size(), budget * 9 / 10) << "the budget is used, not wasted";
      EXPECT_GT(error, 0);
    }
    if (previous_error >= 0) {
      EXPECT_LT(error, previous_error) << "more budget, closer to the dense form";
    }
    previous_error = error;
  }
  (*codec)->SetByteBudget(60);  // below w's own stream: w and no cell
  const auto tiny = *(*codec)->Encode(z);
  auto tiny_view = ParseContainer(tiny.data(), tiny.size());
  ASSERT_TRUE(tiny_view.ok());
  EXPECT_EQ(tiny_view->sections[1][2] | (tiny_view->sections[1][3] << 8), 0);
  EXPECT_LE(tiny.size(), (*codec)->MaxBytes(z.Shape()));
  ASSERT_TRUE((*codec)->Decode(tiny.data(), tiny.size()).ok());
  (*codec)->SetByteBudget(0);
  EXPECT_EQ((*codec)->id(), CodecId::kLearnedHyperprior);
  EXPECT_EQ(*(*codec)->Encode(z), dense);
}

// Bad sparse messages: truncations, resealed bit flips anywhere (mask and y streams
// included), a forged kept count or mask: an error or a finite map, never a crash.
TEST(LearnedSparse, CorruptOrForgedMessagesAreErrorsNeverCrashes) {
  auto codec = LoadLearnedCodec(V2V_SOURCE_DIR "/deploy/models/codec/model.pt");
  ASSERT_TRUE(codec.ok()) << codec.status();
  (*codec)->SetByteBudget(kOnePacket);
  const auto good = *(*codec)->Encode(FixedFrameZ());
  ASSERT_TRUE((*codec)->Decode(good.data(), good.size()).ok());
  for (size_t cut = 0; cut < good.size(); cut += 1 + good.size() / 30) EXPECT_FALSE((*codec)->Decode(good.data(), cut).ok());
  std::mt19937 rng(9);
  int errors = 0;
  for (int k = 0; k < 60; ++k) {
    auto b = good;
    b[kContainerHeaderBytes + rng() % (b.size() - kContainerHeaderBytes)] ^= static_cast<uint8_t>(1u << (rng() % 8));
    ResealPayload(b);
    auto r = (*codec)->Decode(b.data(), b.size());
    if (!r.ok()) {
      ++errors;
      continue;
    }
    EXPECT_EQ(r->Elements(), 64 * 100 * 40);
    for (float v : r->data) ASSERT_TRUE(std::isfinite(v));
  }
  EXPECT_GT(errors, 40);
  const size_t mask = MaskOffset(good);
  for (size_t forged : {size_t{1001}, size_t{65535}, size_t{0}, size_t{1}}) {
    auto b = good;
    b[mask + 2] = static_cast<uint8_t>(forged & 0xff);
    b[mask + 3] = static_cast<uint8_t>(forged >> 8);
    ResealPayload(b);
    EXPECT_FALSE((*codec)->Decode(b.data(), b.size()).ok()) << "kept count " << forged;
  }
}

// Ranked cells (EncodeRanked, Where2comm's selection): equal priorities are Encode's message
// bit for bit; the cells given priority are sent first, so the part of z_hat they cover comes
// out much closer to the dense form's than when the bits decide; any receiver decodes it; a
// priority of the wrong size, not finite or without a budget is an error.
TEST(LearnedSparse, RankedCellsGoFirstAndAnyReceiverDecodesThem) {
  auto codec = LoadLearnedCodec(V2V_SOURCE_DIR "/deploy/models/codec/model.pt");
  ASSERT_TRUE(codec.ok()) << codec.status();
  const FeatureMap& z = FixedFrameZ();
  ASSERT_GT(z.Elements(), 0);
  const size_t rows = 50, cols = 20;
  EXPECT_EQ((*codec)->EncodeRanked(z, std::vector<float>(rows * cols, 0.f)).status().code(), StatusCode::kInvalidArgument)
      << "no budget";
  const FeatureMap dense_hat = [&] {
    const auto d = *(*codec)->Encode(z);
    return *(*codec)->Decode(d.data(), d.size());
  }();
  (*codec)->SetByteBudget(kOnePacket);
  const auto by_bits = *(*codec)->Encode(z);
  EXPECT_EQ(*(*codec)->EncodeRanked(z, std::vector<float>(rows * cols, 0.5f)), by_bits) << "equal priorities: the bits decide";
  const FeatureMap bits_hat = *(*codec)->Decode(by_bits.data(), by_bits.size());
  // Priority to the 60 latent cells the bits-ranked message gets most wrong.
  auto cell_error = [&](const FeatureMap& hat, size_t cell) {
    const size_t r = cell / cols, c = cell % cols;
    double e = 0;
    for (int ch = 0; ch < z.channels; ++ch)
      for (size_t dy = 0; dy < 2; ++dy)
        for (size_t dx = 0; dx < 2; ++dx) {
          const size_t i = (static_cast<size_t>(ch) * z.height + 2 * r + dy) * z.width + 2 * c + dx;
          e += (hat.data[i] - dense_hat.data[i]) * (hat.data[i] - dense_hat.data[i]);
        }
    return e;
  };
  std::vector<size_t> cells(rows * cols);
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = i;
  std::sort(cells.begin(), cells.end(), [&](size_t a, size_t b) { return cell_error(bits_hat, a) > cell_error(bits_hat, b); });
  std::vector<float> priority(rows * cols, 0.f);
  double bits_error = 0;
  for (size_t k = 0; k < 60; ++k) {
    priority[cells[k]] = 1.f;
    bits_error += cell_error(bits_hat, cells[k]);
  }
  ASSERT_GT(bits_error, 0);
  const auto ranked = *(*codec)->EncodeRanked(z, priority);
  EXPECT_EQ(ranked, *(*codec)->EncodeRanked(z, priority)) << "deterministic";
  EXPECT_LE(ranked.size(), kOnePacket);
  EXPECT_NE(ranked, by_bits);
  auto ranked_hat = (*codec)->Decode(ranked.data(), ranked.size());
  ASSERT_TRUE(ranked_hat.ok()) << ranked_hat.status();
  double ranked_error = 0;
  for (size_t k = 0; k < 60; ++k) ranked_error += cell_error(*ranked_hat, cells[k]);
  EXPECT_LT(ranked_error, 0.5 * bits_error);
  priority.pop_back();
  EXPECT_EQ((*codec)->EncodeRanked(z, priority).status().code(), StatusCode::kInvalidArgument);
  priority.push_back(std::nanf(""));
  EXPECT_EQ((*codec)->EncodeRanked(z, priority).status().code(), StatusCode::kInvalidArgument);
}

// Training for the sparse form keeps, per sample, the largest prefix of cells by bits that
// fits the sample's budget, and a budgeted forward pass charges the kept cells only.
TEST(LearnedSparse, TrainingKeepsTheCellsTheEncoderWouldKeep) {
  const torch::Tensor bits = torch::tensor({5.f, 1.f, 3.f, 2.f, 4.f, 4.f, 4.f, 4.f}).view({2, 2, 2});
  const torch::Tensor keep = KeptCells(bits, torch::tensor({8.5f, 0.f}));
  ASSERT_EQ(keep.sizes(), (std::vector<int64_t>{2, 1, 2, 2}));
  EXPECT_TRUE(torch::equal(keep[0].flatten(), torch::tensor({1.f, 0.f, 1.f, 0.f})));
  EXPECT_EQ(keep[1].sum().item<float>(), 0.f);
  torch::manual_seed(4);
  HyperpriorNet net(HyperpriorConfig{});
  const torch::Tensor z = torch::rand({2, 64, 16, 16}) * 3;
  torch::manual_seed(5);
  const auto dense = net->forward(z, true);
  torch::manual_seed(5);
  const auto sparse = net->forward(z, true, 52 + 4 + 8 + 64.0 / 8 + 8 + 200);
  EXPECT_TRUE(torch::equal(dense.bits_w, sparse.bits_w));
  for (int n = 0; n < 2; ++n) {
    EXPECT_LT(sparse.bits_y[n].item<double>(), dense.bits_y[n].item<double>());
    EXPECT_LE(sparse.bits_y[n].item<double>(), std::max(0.0, 200 * 8 - sparse.bits_w[n].item<double>()) + 1e-3);
  }
  EXPECT_EQ(sparse.z_hat.sizes(), z.sizes());
}

TEST(LearnedCodec, RoundTripKeepsShapeAndEncodeIsDeterministic) {
  auto codec = LoadLearnedCodec(FreshModel());
  ASSERT_TRUE(codec.ok()) << codec.status();
  EXPECT_EQ((*codec)->shape().z_channels, 64);
  const FeatureMap z = SparseZ(1);
  auto a = (*codec)->Encode(z);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(*a, *(*codec)->Encode(z));
  auto back = (*codec)->Decode(a->data(), a->size());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->channels, 64);
  EXPECT_EQ(back->height, 100);
  EXPECT_EQ(back->width, 40);
  for (float v : back->data) ASSERT_TRUE(std::isfinite(v) && v >= 0);
  auto view = ParseContainer(a->data(), a->size());
  ASSERT_TRUE(view.ok());
  EXPECT_EQ(view->header.latents[0], (Shape3{32, 50, 20}));
  EXPECT_EQ(view->header.latents[1], (Shape3{16, 25, 10}));
}

TEST(LearnedCodec, StreamsStayWithinOnePercentOfTheirIdealLength) {
  auto codec = LoadLearnedCodec(FreshModel());
  ASSERT_TRUE(codec.ok());
  const FeatureMap z = SparseZ(2);
  const auto bytes = *(*codec)->Encode(z);
  const double ideal = *(*codec)->IdealBits(z);
  const double actual = 8.0 * (bytes.size() - kContainerHeaderBytes);
  EXPECT_LT(actual, ideal * 1.01 + 2 * 64 + 64) << "ideal " << ideal / 8 << " bytes";  // + two 8-byte states, word padding
  EXPECT_GE(actual, ideal * 0.99);
}

TEST(LearnedCodec, RejectsWrongShapesAndBadStreamsWithoutCrashing) {
  auto codec = LoadLearnedCodec(FreshModel());
  ASSERT_TRUE(codec.ok());
  EXPECT_FALSE((*codec)->Encode(SparseZ(3, 32, 100, 40)).ok());  // wrong channels
  EXPECT_FALSE((*codec)->Encode(SparseZ(3, 64, 98, 40)).ok());   // not divisible by 4
  const auto good = *(*codec)->Encode(SparseZ(4));
  std::mt19937 rng(5);
  for (size_t cut = 0; cut < good.size(); cut += 1 + good.size() / 30) EXPECT_FALSE((*codec)->Decode(good.data(), cut).ok());
  // Resealed corruptions reach the rANS decoders and the hyper-synthesis: an error or a
  // finite map of the right shape, never a crash.
  int errors = 0;
  for (int k = 0; k < 60; ++k) {
    auto b = good;
    b[kContainerHeaderBytes + rng() % (b.size() - kContainerHeaderBytes)] ^= static_cast<uint8_t>(1u << (rng() % 8));
    const uint32_t pay = Crc32c(b.data() + kContainerHeaderBytes, b.size() - kContainerHeaderBytes);
    for (int i = 0; i < 4; ++i) b[44 + i] = static_cast<uint8_t>(pay >> (8 * i));
    auto r = (*codec)->Decode(b.data(), b.size());
    if (!r.ok()) {
      ++errors;
      continue;
    }
    EXPECT_EQ(r->Elements(), 64 * 100 * 40);
  }
  EXPECT_GT(errors, 50);  // the final-state check catches nearly every flip
  auto other = MakeQuantZstdCodec()->Encode(SparseZ(6));
  EXPECT_FALSE((*codec)->Decode(other->data(), other->size()).ok());
}

TEST(LearnedCodec, MissingOrCorruptModelFilesAreErrors) {
  EXPECT_FALSE(LoadLearnedCodec("/nonexistent/model.pt").ok());
  const std::string p = (fs::temp_directory_path() / "v2v_bad_codec.pt").string();
  WriteAll(p, {1, 2, 3, 4});
  EXPECT_FALSE(LoadLearnedCodec(p).ok());
  auto b = ReadAll(FreshModel());
  b.resize(b.size() / 2);
  WriteAll(p, b);
  EXPECT_FALSE(LoadLearnedCodec(p).ok());
}

TEST(HyperSynthesis, MatchesTorchAndGivesTheSameIndexesAtAnyThreadCount) {
  torch::manual_seed(4);
  HyperpriorNet net(HyperpriorConfig{});
  net->eval();
  torch::NoGradGuard g;
  const torch::Tensor w_hat = torch::round(torch::randn({1, 16, 25, 10}) * 3);
  const torch::Tensor ref = net->HyperSynthesisLogScale(w_hat).contiguous();
  const torch::Tensor wi = w_hat.to(torch::kInt32).contiguous();
  const std::vector<int32_t> w(wi.data_ptr<int32_t>(), wi.data_ptr<int32_t>() + wi.numel());
  auto conv = [](const torch::nn::Conv2d& c) {
    const torch::Tensor k = c->weight.contiguous(), b = c->bias.contiguous();
    return Conv3x3Weights{static_cast<int>(k.size(1)), static_cast<int>(k.size(0)),
                          std::vector<float>(k.data_ptr<float>(), k.data_ptr<float>() + k.numel()),
                          std::vector<float>(b.data_ptr<float>(), b.data_ptr<float>() + b.numel())};
  };
  const HyperSynthesisWeights hs{conv(net->hs1), conv(net->hs2)};
  ASSERT_TRUE(hs.Validate(16, 32).ok());
  const std::vector<float> mine = HyperSynthesisLogScale(hs, w, 25, 10);
  ASSERT_EQ(mine.size(), static_cast<size_t>(ref.numel()));
  double worst = 0;
  for (size_t i = 0; i < mine.size(); ++i) worst = std::max(worst, std::fabs(double(mine[i]) - ref.data_ptr<float>()[i]));
  EXPECT_LT(worst, 1e-4);
  const auto idx1 = ScaleIndexes(hs, w, 16, 25, 10);
  at::set_num_threads(2);
  EXPECT_EQ(ScaleIndexes(hs, w, 16, 25, 10), idx1);
  at::set_num_threads(1);
  // Index semantics: the smallest table scale not below sigma.
  const auto table = ScaleTable();
  for (size_t i = 0; i < mine.size(); i += 97) {
    const double sigma = std::exp(static_cast<double>(mine[i]));
    const int k = idx1[i];
    if (sigma > kScaleMin && sigma < kScaleMax) {
      EXPECT_GE(table[k] * (1 + 1e-9), sigma);
      if (k > 0) {
        EXPECT_LT(table[k - 1], sigma * (1 + 1e-9));
      }
    }
  }
  EXPECT_EQ(ScaleIndexOf(NAN, kScaleMin, kScaleMax, kScaleLevels), kScaleLevels - 1);
  EXPECT_EQ(ScaleIndexOf(-100, kScaleMin, kScaleMax, kScaleLevels), 0);
}

// The hyper-synthesis as first written: per output element, the bias, then input channel,
// kernel row, kernel column, skipping taps outside the map. The fast one must give the same
// floats (the scale indexes of every message ever sent depend on them). This build targets
// baseline x86-64 (no FMA), so the compiler cannot contract these products either.
std::vector<float> CanonicalConv3x3(const Conv3x3Weights& cw, const std::vector<float>& in, int h, int w) {
  std::vector<float> out(static_cast<size_t>(cw.out) * h * w);
  for (int co = 0; co < cw.out; ++co)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float v = cw.bias[co];
        for (int ci = 0; ci < cw.in; ++ci)
          for (int ky = 0; ky < 3; ++ky)
            for (int kx = 0; kx < 3; ++kx) {
              const int yy = y + ky - 1, xx = x + kx - 1;
              if (yy < 0 || yy >= h || xx < 0 || xx >= w) continue;
              v += cw.weight[(static_cast<size_t>(co) * cw.in + ci) * 9 + ky * 3 + kx] * in[(static_cast<size_t>(ci) * h + yy) * w + xx];
            }
        out[(static_cast<size_t>(co) * h + y) * w + x] = v;
      }
  return out;
}

std::vector<float> CanonicalLogScale(const HyperSynthesisWeights& wt, const std::vector<int32_t>& w_hat, int h, int w) {
  const std::vector<float> a = CanonicalConv3x3(wt.hs1, std::vector<float>(w_hat.begin(), w_hat.end()), h, w);
  const int hidden = wt.hs2.in, H = 2 * h, W = 2 * w;
  std::vector<float> up(static_cast<size_t>(hidden) * H * W);
  for (int c = 0; c < hidden; ++c)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        up[(static_cast<size_t>(c) * H + y) * W + x] = std::max(0.0f, a[(static_cast<size_t>(c * 4 + (y % 2) * 2 + x % 2) * h + y / 2) * w + x / 2]);
  return CanonicalConv3x3(wt.hs2, up, H, W);
}

TEST(HyperSynthesis, FastConvolutionGivesTheCanonicalOrdersFloatsExactly) {
  std::mt19937_64 rng(11);
  std::normal_distribution<float> n(0.0f, 0.2f);
  auto random_conv = [&](int in, int out) {
    Conv3x3Weights c{in, out, std::vector<float>(static_cast<size_t>(in) * out * 9), std::vector<float>(static_cast<size_t>(out))};
    for (float& v : c.weight) v = n(rng);
    for (float& v : c.bias) v = n(rng);
    return c;
  };
  // The shipped shape, and one whose output channels do not fill the 4-channel blocks.
  for (const auto& [h, w, wc, hidden, yc] : std::vector<std::tuple<int, int, int, int, int>>{
           {25, 10, 16, 8, 32}, {1, 1, 16, 8, 32}, {1, 7, 16, 8, 32}, {6, 1, 16, 8, 32}, {3, 4, 16, 8, 32}, {9, 5, 5, 3, 7}}) {
    const HyperSynthesisWeights hs{random_conv(wc, 4 * hidden), random_conv(hidden, yc)};
    ASSERT_TRUE(hs.Validate(wc, yc).ok());
    std::vector<int32_t> w_hat(static_cast<size_t>(wc) * h * w);
    for (int32_t& v : w_hat) v = static_cast<int32_t>(rng() % 13) - 6;
    const std::vector<float> fast = HyperSynthesisLogScale(hs, w_hat, h, w), slow = CanonicalLogScale(hs, w_hat, h, w);
    ASSERT_EQ(fast.size(), slow.size());
    size_t differing = 0;
    for (size_t i = 0; i < fast.size(); ++i) differing += !(fast[i] == slow[i]);  // +0 == -0: a zero's sign moves no index
    EXPECT_EQ(differing, 0u) << h << "x" << w;
  }
}

// A receiver rejects a learned-codec message above MaxBytes before decoding it: the shipped
// codec stays far below it on real-looking maps and within it on absurd ones.
TEST(ShippedCodecBound, EncodeStaysWithinMaxBytes) {
  auto codec = LoadLearnedCodec(V2V_SOURCE_DIR "/deploy/models/codec_joint/model.pt");
  ASSERT_TRUE(codec.ok()) << codec.status();
  const FeatureMap real = SparseZ(3);
  FeatureMap absurd = real;
  for (size_t i = 0; i < absurd.data.size(); ++i) absurd.data[i] = (i % 7 == 0 ? 1e5f : -3e4f) * static_cast<float>(i % 5);
  for (const FeatureMap& m : {real, absurd}) {
    auto bytes = (*codec)->Encode(m);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    EXPECT_LE(bytes->size(), (*codec)->MaxBytes(m.Shape()));
  }
  EXPECT_LT((*codec)->Encode(real)->size() * 20, (*codec)->MaxBytes(real.Shape()));
  EXPECT_EQ((*codec)->MaxBytes(Shape3{63, 100, 40}), 0u) << "a shape it cannot code";
}

// z_hat is bit-identical between a 1-thread process and a 2-thread one, at fp32 and (where
// the CPU has it) with the synthesis at bf16.
void ExpectCrossProcessDecodeIsBitIdentical(Precision synthesis, size_t budget = 0) {
  at::set_num_threads(1);
  const std::string model = V2V_SOURCE_DIR "/deploy/models/codec/model.pt";  // the shipped one: must exist
  auto codec = LoadLearnedCodec(model);
  ASSERT_TRUE(codec.ok()) << codec.status();
  (*codec)->SetSynthesisPrecision(synthesis);
  (*codec)->SetByteBudget(budget);
  const auto bytes = *(*codec)->Encode(SparseZ(7));
  const auto mine = Bytes(*(*codec)->Decode(bytes.data(), bytes.size()));
  const fs::path dir = fs::temp_directory_path() / ("v2v_det_" + std::to_string(getpid()));
  fs::create_directories(dir);
  WriteAll((dir / "msg.bin").string(), bytes);
  // The other process: learned_codec_decode_child.cc, 2 threads.
  const std::string cmd = std::string(V2V_DECODE_CHILD) + " " + model + " " + (dir / "msg.bin").string() + " " +
                          (dir / "zhat.bin").string() + (synthesis == Precision::kBFloat16 ? " bf16" : "") + " > " +
                          (dir / "child.log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "child failed; see " << dir / "child.log";
  const auto theirs = ReadAll((dir / "zhat.bin").string());
  ASSERT_EQ(theirs.size(), mine.size());
  EXPECT_TRUE(theirs == mine) << "z_hat differs between a 1-thread and a 2-thread process";
  fs::remove_all(dir);
}

TEST(LearnedCodecDeterminism, CrossProcessDecodeIsBitIdentical) { ExpectCrossProcessDecodeIsBitIdentical(Precision::kFloat32); }
TEST(LearnedCodecDeterminism, CrossProcessSparseDecodeIsBitIdentical) {
  ExpectCrossProcessDecodeIsBitIdentical(Precision::kFloat32, kOnePacket);
}

TEST(LearnedCodecDeterminism, CrossProcessBf16DecodeIsBitIdentical) {
  if (!CpuHasNativeBf16()) GTEST_SKIP() << "no AVX512_BF16 on this CPU";
  ExpectCrossProcessDecodeIsBitIdentical(Precision::kBFloat16);
}

// A bf16 synthesis moves z_hat by bfloat16 rounding only; Encode's bytes do not move at all.
TEST(LearnedCodec, Bf16SynthesisStaysWithinRoundingAndLeavesTheBitstream) {
  if (!CpuHasNativeBf16()) GTEST_SKIP() << "no AVX512_BF16 on this CPU";
  auto codec = LoadLearnedCodec(V2V_SOURCE_DIR "/deploy/models/codec/model.pt");
  ASSERT_TRUE(codec.ok()) << codec.status();
  const FeatureMap z = SparseZ(9);
  const auto bytes = *(*codec)->Encode(z);
  const FeatureMap fp32 = *(*codec)->Decode(bytes.data(), bytes.size());
  (*codec)->SetSynthesisPrecision(Precision::kBFloat16);
  EXPECT_EQ(*(*codec)->Encode(z), bytes);
  const FeatureMap bf16 = *(*codec)->Decode(bytes.data(), bytes.size());
  ASSERT_EQ(bf16.data.size(), fp32.data.size());
  double err = 0, scale = 0;
  for (size_t i = 0; i < fp32.data.size(); ++i) {
    err = std::max(err, static_cast<double>(std::abs(bf16.data[i] - fp32.data[i])));
    scale = std::max(scale, static_cast<double>(std::abs(fp32.data[i])));
  }
  EXPECT_GT(err, 0) << "bf16 set but the synthesis ran fp32";
  EXPECT_LT(err, 0.05 * scale);
}

// DecodeWindow synthesises only the window, with each conv's halo: the window's cells are
// Decode's up to float rounding wherever it lies (corners, odd and even starts, one cell, the
// whole map), at fp32 and bf16; every other cell is zero; bad windows are errors.
TEST(LearnedCodec, DecodeWindowGivesTheWholeDecodesCellsInTheWindow) {
  auto codec = LoadLearnedCodec(V2V_SOURCE_DIR "/deploy/models/codec/model.pt");
  ASSERT_TRUE(codec.ok()) << codec.status();
  const FeatureMap z = SparseZ(11);
  std::vector<Precision> precisions = {Precision::kFloat32};
  if (CpuHasNativeBf16()) precisions.push_back(Precision::kBFloat16);
  for (size_t budget : {size_t{0}, kOnePacket}) {
    (*codec)->SetByteBudget(budget);
    const auto bytes = *(*codec)->Encode(z);
    for (Precision p : precisions) {
      (*codec)->SetSynthesisPrecision(p);
      const FeatureMap whole = *(*codec)->Decode(bytes.data(), bytes.size());
      double scale = 0;
      for (float v : whole.data) scale = std::max(scale, static_cast<double>(std::abs(v)));
      ASSERT_GT(scale, 0);
      for (const CellWindow& w : {CellWindow{0, 16, 0, 16}, CellWindow{37, 33, 7, 25}, CellWindow{84, 16, 24, 16},
                                  CellWindow{50, 1, 19, 1}, CellWindow{1, 98, 1, 38}, CellWindow{0, 100, 0, 40}}) {
        auto part = (*codec)->DecodeWindow(bytes.data(), bytes.size(), w);
        ASSERT_TRUE(part.ok()) << part.status();
        ASSERT_EQ(part->Shape(), whole.Shape());
        double inside = 0, outside = 0;
        for (int c = 0; c < 64; ++c)
          for (int r = 0; r < 100; ++r)
            for (int x = 0; x < 40; ++x) {
              const size_t i = (static_cast<size_t>(c) * 100 + r) * 40 + x;
              const bool in = r >= w.row0 && r < w.row0 + w.rows && x >= w.col0 && x < w.col0 + w.cols;
              (in ? inside : outside) = std::max(in ? inside : outside, static_cast<double>(std::abs(part->data[i] - (in ? whole.data[i] : 0.0f))));
            }
        EXPECT_LT(inside, 1e-5 * scale) << PrecisionName(p) << " window " << w.row0 << "+" << w.rows << ", " << w.col0 << "+" << w.cols;
        EXPECT_EQ(outside, 0.0);
      }
      EXPECT_FALSE((*codec)->DecodeWindow(bytes.data(), bytes.size(), CellWindow{90, 16, 0, 8}).ok());
      EXPECT_FALSE((*codec)->DecodeWindow(bytes.data(), bytes.size(), CellWindow{0, 8, 0, 0}).ok());
    }
  }
}

// The shipped model reproduces the bytes its manifest reports on a fixed test frame.
TEST(ShippedCodec, ReproducesTheManifestBytesOnTheFixedFrame) {
  const std::string dir = V2V_SOURCE_DIR "/deploy/models/codec";
  ASSERT_TRUE(fs::exists(dir + "/manifest.json")) << "the shipped codec is missing";
  std::ifstream mf(dir + "/manifest.json");
  const nlohmann::json m = nlohmann::json::parse(mf);
  const auto& fixed = m.at("fixed_frame");
  const sim::SimConfig config;
  const perception::BevGrid grid;
  auto frames = perception::ComputeFeatureMaps(config, grid, V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt", sim::Split::kTest,
                                               1, fixed.at("frame_stride").get<int>(), 1);
  ASSERT_TRUE(frames.ok()) << frames.status();
  const int which = fixed.at("index").get<int>();
  ASSERT_LT(which, static_cast<int>(frames->size()));
  EXPECT_EQ((*frames)[which].frame, fixed.at("frame").get<int>());
  auto codec = LoadLearnedCodec(dir + "/model.pt");
  ASSERT_TRUE(codec.ok()) << codec.status();
  const auto bytes = *(*codec)->Encode((*frames)[which].z);
  EXPECT_EQ(static_cast<int64_t>(bytes.size()), fixed.at("bytes").get<int64_t>());
  EXPECT_EQ(Crc32c(bytes.data(), bytes.size()), fixed.at("crc32c").get<uint32_t>());
}

// The codec-λ sweep's models (deploy/models/codec_sweep, used by `v2v stress --axis
// codec-lambda`): every λ in the manifest loads, and a smaller λ codes the fixed frame smaller.
TEST(ShippedCodec, LambdaSweepModelsLoadAndOrderByRate) {
  const std::string dir = V2V_SOURCE_DIR "/deploy/models/codec_sweep";
  ASSERT_TRUE(fs::exists(dir + "/manifest.json")) << "the codec sweep's models are missing";
  std::ifstream mf(dir + "/manifest.json");
  const nlohmann::json m = nlohmann::json::parse(mf);
  const nlohmann::json fixed = nlohmann::json::parse(std::ifstream(V2V_SOURCE_DIR "/deploy/models/codec/manifest.json")).at("fixed_frame");
  auto frames = perception::ComputeFeatureMaps(sim::SimConfig(), perception::BevGrid(), V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt",
                                               sim::Split::kTest, 1, fixed.at("frame_stride").get<int>(), 1);
  ASSERT_TRUE(frames.ok()) << frames.status();
  const FeatureMap& z = (*frames)[fixed.at("index").get<int>()].z;
  std::map<double, size_t> bytes;
  for (const auto& [lambda, file] : m.at("models").items()) {
    auto codec = LoadLearnedCodec(dir + "/" + file.get<std::string>());
    ASSERT_TRUE(codec.ok()) << lambda << ": " << codec.status();
    auto coded = (*codec)->Encode(z);
    ASSERT_TRUE(coded.ok());
    auto back = (*codec)->Decode(coded->data(), coded->size());
    ASSERT_TRUE(back.ok());
    bytes[std::stod(lambda)] = coded->size();
  }
  ASSERT_GE(bytes.size(), 3u);
  size_t previous = 0;
  for (const auto& [lambda, n] : bytes) {
    EXPECT_GT(n, previous) << "lambda " << lambda << " should cost more bits than the smaller lambdas";
    previous = n;
  }
}

}  // namespace
}  // namespace v2v::compression
