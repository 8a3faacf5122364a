// CodecBench on frames made here: sizes and ratios that follow from the codec's format, the
// first message kept, the rANS bench's round trip and bound, Draco's errors within its grid.
#include "compression/codec_bench.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "compression/bitstream_container.h"

namespace v2v::compression {
namespace {

TEST(CodecBenchTest, AFeatureCodecIsMeasuredOnEveryMapAndItsFirstMessageKept) {
  std::vector<FeatureMap> maps(3);
  std::mt19937 rng(3);
  for (FeatureMap& m : maps) {
    m.channels = 4, m.height = 8, m.width = 8;
    m.data.resize(256);
    for (float& x : m.data) x = std::uniform_real_distribution<float>(0, 1)(rng);
  }
  const std::vector<const FeatureMap*> ptrs = {&maps[0], &maps[1], &maps[2]};
  auto raw = MakeRawCodec();
  std::vector<uint8_t> first;
  int progress = 0, ideal_calls = 0;
  FeatureCodecBenchOptions o;
  o.link_mbps = 10;
  o.first_message = &first;
  o.progress = [&](int done) { progress = done; };
  o.ideal_bits = [&](const FeatureMap& m) -> StatusOr<double> { return ++ideal_calls, 32.0 * static_cast<double>(m.Elements()); };
  auto j = BenchFeatureCodec(*raw, ptrs, o);
  ASSERT_TRUE(j.ok()) << j.status().message();
  const double bytes = static_cast<double>(raw->MaxBytes(maps[0].Shape()));  // raw: always the maximum
  EXPECT_DOUBLE_EQ((*j)["bytes_mean"].get<double>(), bytes);
  EXPECT_DOUBLE_EQ((*j)["bytes_max"].get<double>(), bytes);
  EXPECT_DOUBLE_EQ((*j)["bytes_p99"].get<double>(), bytes);
  EXPECT_DOUBLE_EQ((*j)["one_packet_share"].get<double>(), bytes <= kOnePacketBytes ? 1.0 : 0.0);
  EXPECT_DOUBLE_EQ((*j)["bits_per_element"].get<double>(), 8 * bytes / 256);
  EXPECT_DOUBLE_EQ((*j)["ratio_vs_float32"].get<double>(), 1024 / bytes);
  EXPECT_DOUBLE_EQ((*j)["air_time_ms_at_link"].get<double>(), 8 * bytes / 1e4);
  EXPECT_GE((*j)["encode_ms"].get<double>(), 0.0);
  EXPECT_NEAR((*j)["rans_overhead_vs_ideal_pct"].get<double>(), 0.0, 1e-9) << "raw's payload is exactly 32 bits per element";
  EXPECT_EQ(progress, 3);
  EXPECT_EQ(ideal_calls, 3);
  EXPECT_EQ(first.size(), static_cast<size_t>(bytes));
  EXPECT_TRUE(ParseContainer(first.data(), first.size()).ok());
  EXPECT_FALSE(BenchFeatureCodec(*raw, {}, o).ok()) << "no maps";
}

TEST(CodecBenchTest, RansRoundTripsWithinTheTablesBound) {
  auto j = BenchRans(20000, 5);
  ASSERT_TRUE(j.ok()) << j.status().message();
  EXPECT_EQ((*j)["symbols"].get<int>(), 20000);
  EXPECT_GT((*j)["bits_per_symbol"].get<double>(), 0.5);
  EXPECT_GT((*j)["overhead_vs_table_bound_pct"].get<double>(), -0.01) << "no code beats its tables' ideal length";
  EXPECT_LT((*j)["overhead_vs_table_bound_pct"].get<double>(), 1.0);
  EXPECT_FALSE(BenchRans(0).ok());
}

TEST(CodecBenchTest, DracoErrorsStayWithinItsQuantisationGrid) {
  std::vector<LidarPoint> sweep;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-40, 40);
  for (int i = 0; i < 3000; ++i) sweep.push_back({u(rng), u(rng), u(rng) / 20, 0.5f});
  auto j = BenchDraco({&sweep, &sweep}, 11, 25);
  ASSERT_TRUE(j.ok()) << j.status().message();
  EXPECT_DOUBLE_EQ((*j)["points_mean"].get<double>(), 3000);
  // 11 bits over an 80 m box: cells of 80 / 2047 m; a point moves at most half a cell's diagonal.
  const double half_diagonal = 0.5 * std::sqrt(3.0) * 80.0 / 2047.0;
  EXPECT_LE((*j)["error_max_m"].get<double>(), half_diagonal + 1e-6);
  EXPECT_LE((*j)["error_mean_m"].get<double>(), (*j)["error_max_m"].get<double>());
  EXPECT_LT((*j)["bits_per_point"].get<double>(), 128.0) << "smaller than float32 x y z i";
  EXPECT_FALSE(BenchDraco({}, 11, 25).ok());
}

TEST(CodecBenchTest, TheSuiteReportsEveryCodecRansAndDracoAndTabulatesThem) {
  std::vector<FeatureMap> maps(2);
  for (FeatureMap& m : maps) m.channels = 2, m.height = 4, m.width = 4, m.data.assign(32, 0.5f);
  std::vector<std::vector<LidarPoint>> sweeps(2);
  for (auto& s : sweeps)
    for (int i = 0; i < 200; ++i) s.push_back({0.1f * i, 0.05f * i, 1.0f, 0.5f});
  const std::vector<const FeatureMap*> mp = {&maps[0], &maps[1]};
  const std::vector<const std::vector<LidarPoint>*> sp = {&sweeps[0], &sweeps[1]};
  auto raw = MakeRawCodec();
  auto quant = MakeQuantZstdCodec(3);
  CodecSuiteOptions o;
  o.draco_bits = {11, 14};
  o.rans_symbols = 1 << 14;
  o.dump_dir = ::testing::TempDir() + "/codec_suite_dump";
  std::vector<std::string> stages;
  o.progress = [&](const std::string& stage, int, int total) {
    EXPECT_EQ(total, 2);
    if (stages.empty() || stages.back() != stage) stages.push_back(stage);
  };
  auto j = BenchCodecSuite({{"raw", raw.get(), {}}, {"quantzstd", quant.get(), {}}}, mp, sp, o);
  ASSERT_TRUE(j.ok()) << j.status().message();
  EXPECT_EQ((*j)["frames"], 2);
  EXPECT_EQ((*j)["z_float32_bytes"], 128);
  EXPECT_TRUE((*j)["feature_codecs"].contains("quantzstd"));
  EXPECT_TRUE((*j)["draco"].contains("14_bits"));
  EXPECT_TRUE((*j).contains("rans"));
  EXPECT_EQ(stages, (std::vector<std::string>{"codec raw", "codec quantzstd", "draco 11 bits", "draco 14 bits"}));
  EXPECT_TRUE(std::filesystem::exists(o.dump_dir + "/raw.v2vb"));
  const std::string t = CodecSuiteTable(*j);
  EXPECT_NE(t.find("| quantzstd | "), std::string::npos) << t;
  EXPECT_NE(t.find("| 14_bits | "), std::string::npos) << t;
  EXPECT_NE(t.find("rANS: "), std::string::npos) << t;
  EXPECT_FALSE(j->contains("one_packet_share")) << "only for the learned codec";
  auto named = BenchCodecSuite({{"learned", raw.get(), {}}}, mp, sp, o);
  ASSERT_TRUE(named.ok());
  EXPECT_EQ((*named)["one_packet_share"], (*named)["feature_codecs"]["learned"]["one_packet_share"]);
  EXPECT_EQ((*named)["learned_bytes_p99"], (*named)["feature_codecs"]["learned"]["bytes_p99"]);
  auto targeted = BenchCodecSuite({{"learned", raw.get(), {}}, {"learned_sparse", quant.get(), {}}}, mp, sp, o);
  ASSERT_TRUE(targeted.ok());
  EXPECT_EQ((*targeted)["learned_bytes_p99"], (*targeted)["feature_codecs"]["learned_sparse"]["bytes_p99"])
      << "the rate-targeted form's where the suite has it";
  EXPECT_NE((*targeted)["learned_bytes_p99"], (*targeted)["feature_codecs"]["learned"]["bytes_p99"]);
  EXPECT_FALSE(BenchCodecSuite({}, mp, {}, o).ok());
}

}  // namespace
}  // namespace v2v::compression
