#include "compression/draco_lidar_codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <tuple>

namespace v2v::compression {
namespace {

std::vector<LidarPoint> Cloud(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> xy(-80, 80), z(-2, 3), i(0, 1);
  std::vector<LidarPoint> p(n);
  for (auto& q : p) q = {xy(rng), xy(rng), z(rng), i(rng)};
  return p;
}

TEST(DracoLidar, RoundTripWithinTheQuantisationBound) {
  const auto pts = Cloud(5000, 1);
  DracoOptions o;
  o.position_bits = 14;
  auto bytes = EncodeLidarDraco(pts, o);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_LT(bytes->size(), pts.size() * 16 / 2);
  auto back = DecodeLidarDraco(bytes->data(), bytes->size());
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->size(), pts.size());
  // Draco reorders points: match each decoded point to its nearest original through a grid.
  const float step = 160.0f / ((1 << o.position_bits) - 1);  // bounding cube 160 m
  const float bound = step * 0.5f * 1.01f + 1e-4f;
  std::multimap<std::tuple<int, int, int>, LidarPoint> grid;
  auto key = [](const LidarPoint& q) {
    return std::make_tuple(int(std::floor(q.x)), int(std::floor(q.y)), int(std::floor(q.z)));
  };
  for (const auto& q : pts) grid.emplace(key(q), q);
  float worst = 0, worst_i = 0;
  for (const auto& d : *back) {
    float best = 1e9, best_i = 1e9;
    const auto [kx, ky, kz] = key(d);
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int c = -1; c <= 1; ++c) {
          auto range = grid.equal_range({kx + a, ky + b, kz + c});
          for (auto it = range.first; it != range.second; ++it) {
            const float e = std::max({std::fabs(it->second.x - d.x), std::fabs(it->second.y - d.y), std::fabs(it->second.z - d.z)});
            if (e < best) best = e, best_i = std::fabs(it->second.intensity - d.intensity);
          }
        }
    worst = std::max(worst, best);
    worst_i = std::max(worst_i, best_i);
  }
  EXPECT_LE(worst, bound);
  EXPECT_LE(worst_i, 1.0f / 255 + 1e-3f);
}

// Every quantisation the encoder accepts and several cloud sizes decode (the kd-tree's own
// point count sits where CheckDracoHeader reads it), and a buffer whose kd-tree section
// declares another count — a fuzzed ~3e9 made Draco spin for ~10 s (in the fuzz corpus now) — is
// refused before Draco runs.
TEST(DracoLidar, EveryQuantisationDecodesAndAForgedKdTreeCountIsRefused) {
  for (int bits : {6, 8, 11, 14, 16, 20})
    for (int n : {1, 17, 3000}) {
      DracoOptions o;
      o.position_bits = bits;
      auto bytes = EncodeLidarDraco(Cloud(n, static_cast<uint64_t>(bits * 100 + n)), o);
      ASSERT_TRUE(bytes.ok()) << bytes.status();
      auto back = DecodeLidarDraco(bytes->data(), bytes->size());
      ASSERT_TRUE(back.ok()) << bits << " bits, " << n << " points: " << back.status();
      EXPECT_EQ(back->size(), static_cast<size_t>(n));
      // The Draco buffer ends the container; its kd-tree count is 32 bytes into it.
      const size_t draco_at = [&] {
        for (size_t i = 0; i + 5 <= bytes->size(); ++i)
          if (std::memcmp(bytes->data() + i, "DRACO", 5) == 0) return i;
        return bytes->size();
      }();
      ASSERT_LT(draco_at + 36, bytes->size());
      const std::vector<uint8_t> draco(bytes->begin() + static_cast<std::ptrdiff_t>(draco_at), bytes->end());
      ASSERT_TRUE(DecodeDracoBuffer(draco.data(), draco.size(), static_cast<uint32_t>(n)).ok());
      std::vector<uint8_t> forged = draco;
      forged[35] = 0xb5;
      auto bad = DecodeDracoBuffer(forged.data(), forged.size(), static_cast<uint32_t>(n));
      ASSERT_FALSE(bad.ok());
      EXPECT_NE(bad.status().message().find("kd-tree point count"), std::string::npos) << bad.status();
    }
}

// Only the bitstream version and attribute table our encoder writes reach Draco: a fuzzed
// 2.2 buffer (fuzz/corpus/fuzz_draco/fuzz_draco-oom-6fbe...) made Draco's older kd-tree path
// ask for 3.4 GB, and an attribute of another type or width sizes Draco's buffers from fields
// we never write. Each forgery is refused with a reason before Draco runs.
TEST(DracoLidar, OnlyOurBitstreamVersionAndAttributeTableReachDraco) {
  const auto bytes = *EncodeLidarDraco(Cloud(17, 5));
  size_t at = 0;
  while (at + 5 <= bytes.size() && std::memcmp(bytes.data() + at, "DRACO", 5) != 0) ++at;
  ASSERT_LT(at + 40, bytes.size());
  const std::vector<uint8_t> draco(bytes.begin() + static_cast<std::ptrdiff_t>(at), bytes.end());
  ASSERT_TRUE(DecodeDracoBuffer(draco.data(), draco.size(), 17).ok());
  struct Forgery {
    size_t byte;
    uint8_t value;
    const char* reason;
  };
  for (const Forgery& f : {Forgery{6, 2, "bitstream 2.2"}, Forgery{6, 0, "bitstream 2.0"}, Forgery{15, 2, "attribute table"},
                           Forgery{16, 3, "attribute table"}, Forgery{18, 10 /* DT_FLOAT64 */, "attribute table"},
                           Forgery{19, 200, "attribute table"}, Forgery{24, 2, "attribute table"}, Forgery{26, 7, "attribute table"}}) {
    std::vector<uint8_t> forged = draco;
    ASSERT_NE(forged[f.byte], f.value) << f.byte;
    forged[f.byte] = f.value;
    auto r = DecodeDracoBuffer(forged.data(), forged.size(), 17);
    ASSERT_FALSE(r.ok()) << "byte " << f.byte;
    EXPECT_NE(r.status().message().find(f.reason), std::string::npos) << "byte " << f.byte << ": " << r.status();
  }
  // Cut inside the attribute table: refused as a short table, not read past the end.
  auto cut = DecodeDracoBuffer(draco.data(), 20, 17);
  EXPECT_FALSE(cut.ok());
}

TEST(DracoLidar, EmptyCloudRoundTrips) {
  auto bytes = EncodeLidarDraco({});
  ASSERT_TRUE(bytes.ok());
  auto back = DecodeLidarDraco(bytes->data(), bytes->size());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->empty());
}

TEST(DracoLidar, BadInputIsRejected) {
  auto pts = Cloud(10, 2);
  pts[3].x = NAN;
  EXPECT_FALSE(EncodeLidarDraco(pts).ok());
  DracoOptions o;
  o.position_bits = 0;
  EXPECT_FALSE(EncodeLidarDraco(Cloud(10, 2), o).ok());
  const auto bytes = *EncodeLidarDraco(Cloud(500, 3));
  std::mt19937 rng(4);
  for (int k = 0; k < 50; ++k) {
    auto b = bytes;
    b[rng() % b.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    EXPECT_FALSE(DecodeLidarDraco(b.data(), b.size()).ok());
  }
  // Garbage handed straight to Draco (no checksum in the way) must fail cleanly.
  std::vector<uint8_t> junk(bytes.begin() + 58, bytes.end());
  for (int k = 0; k < 200; ++k) {
    auto b = junk;
    for (int f = 0; f < 3; ++f) b[rng() % b.size()] = static_cast<uint8_t>(rng());
    auto r = DecodeDracoBuffer(b.data(), b.size(), 500);
    if (r.ok()) {
      EXPECT_EQ(r->size(), 500u);
    }
  }
  EXPECT_FALSE(DecodeDracoBuffer(junk.data(), junk.size(), kMaxLidarPoints + 1).ok());
}

}  // namespace
}  // namespace v2v::compression
