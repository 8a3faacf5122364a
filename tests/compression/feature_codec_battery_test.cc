// The same battery for every feature codec (STYLE.md: one test battery per codec family).
// The learned codec joins this battery in tests/compression/learned_codec_test.cc.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "compression/feature_codec.h"

namespace v2v::compression {
namespace {

// A sparse, non-negative map like the backbone's ReLU output.
FeatureMap SparseMap(int c, int h, int w, uint64_t seed) {
  FeatureMap m{c, h, w, std::vector<float>(static_cast<size_t>(c) * h * w, 0.0f)};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 4.0f);
  for (auto& v : m.data)
    if (rng() % 10 == 0) v = u(rng);
  return m;
}

struct CodecCase {
  const char* name;
  std::function<std::unique_ptr<FeatureCodec>()> make;
  double max_abs_error;  // per element, for SparseMap's range of 4
};

class FeatureCodecBattery : public ::testing::TestWithParam<CodecCase> {};

TEST_P(FeatureCodecBattery, RoundTripKeepsShapeAndErrorBound) {
  auto codec = GetParam().make();
  const FeatureMap m = SparseMap(8, 20, 12, 1);
  auto bytes = codec->Encode(m);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  auto back = codec->Decode(bytes->data(), bytes->size());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->channels, 8);
  EXPECT_EQ(back->height, 20);
  EXPECT_EQ(back->width, 12);
  double worst = 0;
  for (size_t i = 0; i < m.data.size(); ++i) worst = std::max(worst, std::fabs(double(m.data[i]) - back->data[i]));
  EXPECT_LE(worst, GetParam().max_abs_error);
}

TEST_P(FeatureCodecBattery, EncodeIsDeterministic) {
  auto codec = GetParam().make();
  const FeatureMap m = SparseMap(4, 16, 16, 2);
  EXPECT_EQ(*codec->Encode(m), *codec->Encode(m));
}

TEST_P(FeatureCodecBattery, RejectsInvalidMaps) {
  auto codec = GetParam().make();
  FeatureMap m = SparseMap(2, 4, 4, 3);
  m.data[5] = NAN;
  EXPECT_FALSE(codec->Encode(m).ok());
  m.data.pop_back();
  EXPECT_FALSE(codec->Encode(m).ok());
  EXPECT_FALSE(codec->Encode(FeatureMap{}).ok());
}

TEST_P(FeatureCodecBattery, CorruptedTruncatedAndForeignStreamsAreErrorsNotCrashes) {
  auto codec = GetParam().make();
  const auto bytes = *codec->Encode(SparseMap(4, 10, 10, 4));
  std::mt19937 rng(5);
  for (size_t cut = 0; cut < bytes.size(); cut += 1 + bytes.size() / 40)
    EXPECT_FALSE(codec->Decode(bytes.data(), cut).ok()) << cut;
  for (int k = 0; k < 100; ++k) {
    auto b = bytes;
    b[rng() % b.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    EXPECT_FALSE(codec->Decode(b.data(), b.size()).ok());  // checksums catch every single flip
  }
  std::vector<uint8_t> noise(300);
  for (auto& v : noise) v = static_cast<uint8_t>(rng());
  EXPECT_FALSE(codec->Decode(noise.data(), noise.size()).ok());
  // Another codec's valid stream.
  auto other = (codec->id() == CodecId::kRawFloat32 ? MakeQuantZstdCodec() : MakeRawCodec())->Encode(SparseMap(2, 3, 3, 6));
  EXPECT_FALSE(codec->Decode(other->data(), other->size()).ok());
}

TEST_P(FeatureCodecBattery, EncodeStaysWithinMaxBytes) {
  auto codec = GetParam().make();
  FeatureMap noise{6, 10, 14, std::vector<float>(6 * 10 * 14)};
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<float> u(-1e6f, 1e6f);
  for (float& v : noise.data) v = u(rng);  // incompressible
  for (const FeatureMap& m : {SparseMap(8, 20, 12, 3), noise}) {
    auto bytes = codec->Encode(m);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    EXPECT_LE(bytes->size(), codec->MaxBytes(m.Shape()));
  }
}

// DecodeWindow's window holds Decode's values; a window that is empty or leaves the map is an
// error, not a crash.
TEST_P(FeatureCodecBattery, DecodeWindowHoldsDecodesCellsAndRejectsBadWindows) {
  auto codec = GetParam().make();
  const FeatureMap m = SparseMap(3, 20, 12, 7);
  const auto bytes = *codec->Encode(m);
  const FeatureMap whole = *codec->Decode(bytes.data(), bytes.size());
  const CellWindow w{5, 7, 2, 9};
  auto part = codec->DecodeWindow(bytes.data(), bytes.size(), w);
  ASSERT_TRUE(part.ok()) << part.status();
  ASSERT_EQ(part->Shape(), whole.Shape());
  for (int c = 0; c < 3; ++c)
    for (int r = w.row0; r < w.row0 + w.rows; ++r)
      for (int x = w.col0; x < w.col0 + w.cols; ++x) {
        const size_t i = (static_cast<size_t>(c) * 20 + r) * 12 + x;
        ASSERT_EQ(part->data[i], whole.data[i]) << c << " " << r << " " << x;
      }
  for (const CellWindow& bad : {CellWindow{0, 0, 0, 12}, CellWindow{-1, 5, 0, 5}, CellWindow{16, 5, 0, 5}, CellWindow{0, 20, 4, 9}})
    EXPECT_FALSE(codec->DecodeWindow(bytes.data(), bytes.size(), bad).ok()) << bad.row0 << "+" << bad.rows << " " << bad.col0 << "+" << bad.cols;
}

INSTANTIATE_TEST_SUITE_P(Codecs, FeatureCodecBattery,
                         ::testing::Values(CodecCase{"raw", [] { return MakeRawCodec(); }, 0.0},
                                           CodecCase{"quantzstd", [] { return MakeQuantZstdCodec(3); }, 4.0 / 255 / 2 + 1e-5}),
                         [](const ::testing::TestParamInfo<CodecCase>& p) { return std::string(p.param.name); });

TEST(QuantZstdCodec, CompressesSparseMapsWellBelowRaw) {
  const FeatureMap m = SparseMap(64, 100, 40, 7);
  const auto raw = *MakeRawCodec()->Encode(m);
  const auto q = *MakeQuantZstdCodec()->Encode(m);
  EXPECT_LT(q.size() * 4, raw.size());
}

}  // namespace
}  // namespace v2v::compression
