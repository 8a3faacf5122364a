// What `v2v stress` reads off a fleet report: delivery of in-range frames, traffic, accuracy;
// a crashed node (no summary) counts for nothing; a file that is not a report is a clear error.
#include "runtime/fleet/fleet_run_summary.h"

#include <gtest/gtest.h>

namespace v2v::runtime {
namespace {

nlohmann::json Node(uint64_t received, uint64_t rejected, uint64_t out_of_range, uint64_t fused, uint64_t late) {
  return {{"summary",
           {{"received_samples", received}, {"rejected", {{"bad_crc", rejected}}},
            {"link_drops", {{"out_of_range", out_of_range}, {"queue_overflow", 2}, {"lost", 1}}}, {"fused_frames", fused},
            {"window", {{"late", late}, {"stale", 1}}}, {"sent_bytes", 3000}, {"sent_frames", 10}}}};
}

TEST(FleetRunSummaryTest, DeliveryIsTheShareOfInRangeFramesFused) {
  nlohmann::json report = {{"sdvs", {1, 2, 3}},
                           {"nodes", {Node(20, 2, 8, 9, 1), Node(20, 0, 0, 12, 0), {{"id", 3}}}},  // the third crashed
                           {"totals",
                            {{"bytes_on_air_per_s", 250000.0}, {"arrival_latency_ms", {{"p50", 3.0}, {"p99", 40.0}}},
                             {"fused_per_sweep", 1.05}, {"deadline_miss_rate", 0.02}, {"all_ok", false}}},
                           {"accuracy", {{"ap50", 90.5}, {"ap70", 80.25}}}};
  auto s = SummariseFleetRun(report);
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->sdvs, 3u);
  EXPECT_EQ(s->in_range, (20u - 2 - 8) + 20u);
  EXPECT_DOUBLE_EQ(s->on_time_share, 21.0 / 30.0);
  EXPECT_EQ(s->queue_overflow, 4u);
  EXPECT_EQ(s->lost, 2u);
  EXPECT_EQ(s->late, 1u + 1 + 0 + 1);
  EXPECT_DOUBLE_EQ(s->bytes_per_frame, 300.0);
  EXPECT_DOUBLE_EQ(s->on_air_mbps, 2.0);
  EXPECT_DOUBLE_EQ(s->arrival_p99_ms, 40.0);
  EXPECT_DOUBLE_EQ(s->ap70, 80.25);
  EXPECT_FALSE(s->all_ok);
  report.erase("accuracy");  // --no-score
  EXPECT_EQ(SummariseFleetRun(report)->ap70, 0.0);
}

TEST(FleetRunSummaryTest, WhatIsNotAFleetReportIsAClearError) {
  EXPECT_FALSE(SummariseFleetRun(nlohmann::json::parse("[1, 2]")).ok());
  EXPECT_FALSE(SummariseFleetRun(nlohmann::json::object()).ok());
  const nlohmann::json wrong_type = {{"nodes", {Node(1, 0, 0, 1, 0)}}, {"totals", {{"bytes_on_air_per_s", "fast"}}}};
  const auto s = SummariseFleetRun(wrong_type);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("not a fleet report"), std::string::npos) << s.status().message();
  nlohmann::json lying = {{"nodes", {Node(1, 5, 0, 1, 0)}},  // more rejected than received
                          {"totals",
                           {{"bytes_on_air_per_s", 1.0}, {"arrival_latency_ms", {{"p50", 0.0}, {"p99", 0.0}}},
                            {"fused_per_sweep", 0.0}, {"deadline_miss_rate", 0.0}}}};
  ASSERT_TRUE(SummariseFleetRun(lying).ok());
  EXPECT_EQ(SummariseFleetRun(lying)->in_range, 0u) << "no wrap-around";
}

}  // namespace
}  // namespace v2v::runtime
