#include "compression/rans_coder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace v2v::compression {
namespace {

std::vector<double> Geometric(int n, double r) {
  std::vector<double> p(n);
  double s = 0;
  for (int k = 0; k < n; ++k) s += (p[k] = std::pow(r, k));
  for (double& v : p) v /= s;
  return p;
}

int32_t Sample(const std::vector<double>& pmf, std::mt19937& rng) {
  std::discrete_distribution<int> d(pmf.begin(), pmf.end());
  return d(rng);
}

TEST(CdfTable, EverySymbolHasMassAndTheTotalIsExact) {
  auto t = MakeCdfTable({1.0, 0.0, 0.0}, -1);
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->Symbols(), 4);
  EXPECT_TRUE(t->Validate().ok());
  EXPECT_EQ(t->cdf.back(), kRansTotal);
  for (int s = 0; s < 4; ++s) EXPECT_GE(t->cdf[s + 1] - t->cdf[s], 1u);
}

TEST(CdfTable, RejectsBadPmfs) {
  EXPECT_FALSE(MakeCdfTable({}, 0).ok());
  EXPECT_FALSE(MakeCdfTable({0.0, 0.0}, 0).ok());
  EXPECT_FALSE(MakeCdfTable({0.5, -0.1}, 0).ok());
  EXPECT_FALSE(MakeCdfTable({0.5, NAN}, 0).ok());
  EXPECT_FALSE(MakeCdfTable(std::vector<double>(5000, 1.0), 0).ok());
  CdfTable bad{{0, 5, 5, kRansTotal}, 0};
  EXPECT_FALSE(bad.Validate().ok());
  CdfTable overflow{{0, 10, kRansTotal}, INT32_MAX};
  EXPECT_FALSE(overflow.Validate().ok());
}

TEST(Rans, RoundTripsUniformRandomValues) {
  std::mt19937 rng(1);
  auto t = MakeCdfTable(std::vector<double>(200, 1.0 / 200), -100);
  ASSERT_TRUE(t.ok());
  std::vector<int32_t> v(20000), idx(20000, 0);
  for (auto& x : v) x = static_cast<int32_t>(rng() % 200) - 100;
  auto bytes = EncodeWithIndexes(v, idx, {*t});
  ASSERT_TRUE(bytes.ok());
  std::vector<int32_t> out;
  ASSERT_TRUE(DecodeWithIndexes(bytes->data(), bytes->size(), idx, {*t}, &out).ok());
  EXPECT_EQ(out, v);
}

// The decoder looks at value 0's symbol first (rans_coder.cc); every other place of the slot
// must still decode: tables whose range holds 0 at its start, middle or end, or not at all
// (0 is then the escape), values on both sides of 0, and escapes, through both Get and the
// batch decoder.
TEST(Rans, TablesWithZeroAnywhereOrNowhereInTheirRangeRoundTrip) {
  std::mt19937 rng(7);
  std::vector<CdfTable> tables;
  std::vector<std::vector<double>> pmfs;
  for (int32_t offset : {-5, 0, -9, 3, -40, 12}) {
    std::vector<double> p(10);
    for (double& x : p) x = 0.05 + static_cast<double>(rng() % 100);
    auto t = MakeCdfTable(p, offset);
    ASSERT_TRUE(t.ok());
    tables.push_back(*t);
    pmfs.push_back(p);
  }
  std::vector<int32_t> v(30000), idx(30000);
  for (size_t k = 0; k < v.size(); ++k) {
    idx[k] = static_cast<int32_t>(rng() % tables.size());
    const int32_t offset = tables[static_cast<size_t>(idx[k])].offset;
    v[k] = rng() % 20 == 0 ? static_cast<int32_t>(rng() % 200) - 100 : offset + Sample(pmfs[static_cast<size_t>(idx[k])], rng);
  }
  auto bytes = EncodeWithIndexes(v, idx, tables);
  ASSERT_TRUE(bytes.ok());
  std::vector<int32_t> out;
  ASSERT_TRUE(DecodeWithIndexes(bytes->data(), bytes->size(), idx, tables, &out).ok());
  EXPECT_EQ(out, v);
  RansDecoder dec(bytes->data(), bytes->size());
  for (size_t k = 0; k < v.size(); ++k) {
    auto x = dec.Get(tables[static_cast<size_t>(idx[k])]);
    ASSERT_TRUE(x.ok()) << k;
    ASSERT_EQ(*x, v[k]) << k;
  }
  EXPECT_TRUE(dec.Finish().ok());
}

TEST(Rans, SkewedDistributionsWithManyTablesStayWithinOnePercentOfTheEntropyBound) {
  std::mt19937 rng(7);
  std::vector<CdfTable> tables;
  std::vector<std::vector<double>> pmfs;
  for (double r : {0.02, 0.2, 0.5, 0.9}) {
    pmfs.push_back(Geometric(60, r));
    auto t = MakeCdfTable(pmfs.back(), 0);
    ASSERT_TRUE(t.ok());
    tables.push_back(*t);
  }
  const int n = 200000;
  std::vector<int32_t> v(n), idx(n);
  double ideal = 0;
  for (int k = 0; k < n; ++k) {
    idx[k] = static_cast<int32_t>(rng() % tables.size());
    v[k] = Sample(pmfs[idx[k]], rng);
    ideal += IdealBits(v[k], tables[idx[k]]);
  }
  auto bytes = EncodeWithIndexes(v, idx, tables);
  ASSERT_TRUE(bytes.ok());
  EXPECT_LT(8.0 * bytes->size(), ideal * 1.01) << "ideal " << ideal / 8 << " bytes";
  std::vector<int32_t> out;
  ASSERT_TRUE(DecodeWithIndexes(bytes->data(), bytes->size(), idx, tables, &out).ok());
  EXPECT_EQ(out, v);
}

TEST(Rans, EscapesCodeAnyInt32) {
  auto t = MakeCdfTable({0.25, 0.5, 0.25}, -1);
  ASSERT_TRUE(t.ok());
  const std::vector<int32_t> v = {0, 1, -1, 2, -2, 1000, -1000, INT32_MAX, INT32_MIN, 3, -3, 0, 123456789};
  RansEncoder enc;
  for (int32_t x : v) enc.Put(x, *t);
  const auto bytes = enc.Finish();
  RansDecoder dec(bytes.data(), bytes.size());
  for (int32_t x : v) {
    auto y = dec.Get(*t);
    ASSERT_TRUE(y.ok()) << y.status();
    EXPECT_EQ(*y, x);
  }
  EXPECT_TRUE(dec.Finish().ok());
  EXPECT_GT(IdealBits(1000, *t), IdealBits(0, *t));
  // Far from a shifted table's range: |value - offset| beyond 2^31.
  auto shifted = MakeCdfTable({0.5, 0.5}, 5000);
  ASSERT_TRUE(shifted.ok());
  RansEncoder e2;
  for (int32_t x : {INT32_MIN, INT32_MAX, 5000, 5001, -5000}) e2.Put(x, *shifted);
  const auto b2 = e2.Finish();
  RansDecoder d2(b2.data(), b2.size());
  for (int32_t x : {INT32_MIN, INT32_MAX, 5000, 5001, -5000}) EXPECT_EQ(*d2.Get(*shifted), x);
  EXPECT_TRUE(d2.Finish().ok());
}

// The size bound a receiver rejects on (RansMaxStreamBytes) holds for the worst values a
// learned-codec latent can take: every one an escape of the rarest kind, at +-2^14.
TEST(Rans, TheWorstBoundedValuesStayWithinTheStreamBound) {
  auto t = MakeCdfTable({0.5, 0.5}, 0);  // the escape gets a single count of 2^16
  ASSERT_TRUE(t.ok());
  for (size_t n : {size_t{1}, size_t{7}, size_t{1000}, size_t{64000}}) {
    RansEncoder enc;
    for (size_t k = 0; k < n; ++k) enc.Put(k % 2 ? 16384 : -16384, *t);
    const size_t bytes = enc.Finish().size();
    EXPECT_LE(bytes, RansMaxStreamBytes(n)) << n;
    if (n >= 1000) {
      EXPECT_GT(bytes, RansMaxStreamBytes(n) * 3 / 4) << n << ": the bound is not loose by much";
    }
  }
}

TEST(Rans, EmptyInputIsAnEightByteStream) {
  RansEncoder enc;
  const auto bytes = enc.Finish();
  EXPECT_EQ(bytes.size(), 8u);
  RansDecoder dec(bytes.data(), bytes.size());
  EXPECT_TRUE(dec.Finish().ok());
}

TEST(Rans, TruncatedCorruptedAndTrailingStreamsAreErrors) {
  std::mt19937 rng(3);
  auto t = MakeCdfTable(Geometric(30, 0.6), 0);
  ASSERT_TRUE(t.ok());
  std::vector<int32_t> v(5000), idx(5000, 0);
  for (auto& x : v) x = static_cast<int32_t>(rng() % 30);
  const auto bytes = *EncodeWithIndexes(v, idx, {*t});
  std::vector<int32_t> out;
  // Truncated by whole words and by odd lengths.
  for (size_t cut : {size_t{0}, size_t{4}, size_t{7}, bytes.size() / 2, bytes.size() - 4, bytes.size() - 1})
    EXPECT_FALSE(DecodeWithIndexes(bytes.data(), cut, idx, {*t}, &out).ok()) << cut;
  // Trailing data.
  auto longer = bytes;
  longer.insert(longer.end(), {1, 2, 3, 4});
  EXPECT_FALSE(DecodeWithIndexes(longer.data(), longer.size(), idx, {*t}, &out).ok());
  // Bit flips: the decoder always finishes (no crash, bounded output) and nearly always
  // detects the corruption through its final state.
  int detected = 0;
  for (int k = 0; k < 200; ++k) {
    auto flipped = bytes;
    flipped[rng() % flipped.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    const Status s = DecodeWithIndexes(flipped.data(), flipped.size(), idx, {*t}, &out);
    EXPECT_EQ(out.size(), v.size());
    if (!s.ok() || out != v) ++detected;
  }
  EXPECT_EQ(detected, 200);
  // Wrong table index.
  EXPECT_FALSE(DecodeWithIndexes(bytes.data(), bytes.size(), std::vector<int32_t>(5000, 1), {*t}, &out).ok());
}

}  // namespace
}  // namespace v2v::compression
