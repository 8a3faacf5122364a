// `v2v stress` without fleets: each point's fleet gets its method, axis value, directory and
// topics; the sweep's table, JSON and plots come from the reports the runner returns.
#include "vehicle/stress_sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace v2v::vehicle {
namespace {

namespace fs = std::filesystem;

// A fleet report whose delivery and accuracy encode the point: fused = value, AP@0.7 = value.
nlohmann::json FakeReport(double value) {
  const auto fused = static_cast<uint64_t>(value);
  const nlohmann::json node = {{"summary",
                                {{"received_samples", 20}, {"rejected", nlohmann::json::object()},
                                 {"link_drops", {{"out_of_range", 0}, {"queue_overflow", 0}, {"lost", 0}}}, {"fused_frames", fused},
                                 {"window", {{"late", 0}, {"stale", 0}}}, {"sent_bytes", 1000}, {"sent_frames", 10}}}};
  return {{"sdvs", {1, 2}},
          {"nodes", {node}},
          {"totals",
           {{"bytes_on_air_per_s", 1e6}, {"arrival_latency_ms", {{"p50", 1.0}, {"p99", 2.0}}}, {"fused_per_sweep", 1.0},
            {"deadline_miss_rate", 0.0}, {"all_ok", true}}},
          {"accuracy", {{"ap50", 90.0}, {"ap70", value}}}};
}

TEST(StressSweepTest, EachPointIsItsOwnFleetOnTheRadioLink) {
  StressSweepOptions o;
  o.fleet.out = "out/s";
  o.fleet.topic_suffix = "_x";
  o.run_tag = "42";
  o.axis = "range";
  auto f = StressPointSpec(o, "lidar", 120, 3);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->pipeline.method, "lidar");
  EXPECT_EQ(f->link.link, "radio");
  EXPECT_DOUBLE_EQ(f->link.range_m, 120);
  EXPECT_EQ(f->out, "out/s/lidar_range120");
  EXPECT_EQ(f->topic_suffix, "_x_s42_3");
  o.axis = "rate";
  EXPECT_EQ(StressPointSpec(o, "v2vnet", 12, 0)->out, "out/s/v2vnet_12Mbps");
  EXPECT_DOUBLE_EQ(StressPointSpec(o, "v2vnet", 12, 0)->link.rate_mbps, 12);
  o.axis = "sdvs";
  EXPECT_EQ(StressPointSpec(o, "output", 9, 0)->sdvs, 9);
  o.axis = "codec-lambda";
  o.lambda_models = "/nonexistent";
  EXPECT_EQ(StressPointSpec(o, "v2vnet+codec", 4, 0).status().code(), StatusCode::kNotFound);
  o.axis = "colour";
  EXPECT_EQ(StressPointSpec(o, "output", 1, 0).status().code(), StatusCode::kInvalidArgument);
}

TEST(StressSweepTest, TheSweepTabulatesAndPlotsEveryPoint) {
  StressSweepOptions o;
  o.fleet.out = (fs::path(::testing::TempDir()) / "stress_sweep_test").string();
  fs::remove_all(o.fleet.out);
  o.methods = {"output", "v2vnet+codec"};
  o.values = {5, 10};
  std::vector<std::string> ran;
  auto md = RunStressSweep(o, [&](const FleetSpec& f, int index, int total) -> StatusOr<nlohmann::json> {
    EXPECT_EQ(total, 4);
    EXPECT_EQ(index, static_cast<int>(ran.size()));
    ran.push_back(fs::path(f.out).filename().string());
    return FakeReport(f.link.rate_mbps);
  });
  ASSERT_TRUE(md.ok()) << md.status();
  EXPECT_EQ(ran, (std::vector<std::string>{"output_5Mbps", "output_10Mbps", "v2vnet+codec_5Mbps", "v2vnet+codec_10Mbps"}));
  EXPECT_NE(md->find("| v2vnet+codec | 10 | 100 | 8.0 | 50.0 % |"), std::string::npos) << *md;
  std::ifstream in(fs::path(o.fleet.out) / "stress.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["points"].size(), 4u);
  EXPECT_DOUBLE_EQ(j["points"][1]["ap70"].get<double>(), 10);
  EXPECT_EQ(j["points"][1]["report"], "output_10Mbps/report.json");
  EXPECT_EQ(j["options"]["methods"], (std::vector<std::string>{"output", "v2vnet+codec"})) << "the sweep records its settings";
  EXPECT_EQ(j["fleet"]["out"], o.fleet.out) << "and its fleets' base spec";
  EXPECT_GT(fs::file_size(fs::path(o.fleet.out) / "stress_ap.png"), 1000u);
  EXPECT_GT(fs::file_size(fs::path(o.fleet.out) / "stress_delivered.png"), 1000u);
}

TEST(StressSweepTest, APointsEarlierReportIsReadBackOrRefused) {
  FleetSpec f;
  f.out = (fs::path(::testing::TempDir()) / "stress_point_report").string();
  fs::remove_all(f.out);
  EXPECT_EQ(ReadStressPointReport(f).status().code(), StatusCode::kNotFound);
  fs::create_directories(f.out);
  std::ofstream(f.out + "/report.json") << "{\"nodes\": []}";
  EXPECT_EQ(ReadStressPointReport(f).status().code(), StatusCode::kNotFound) << "not a fleet report";
  std::ofstream(f.out + "/report.json") << FakeReport(6).dump();
  auto j = ReadStressPointReport(f);
  ASSERT_TRUE(j.ok()) << j.status();
  EXPECT_TRUE(j->contains("totals"));
}

TEST(StressSweepTest, ARunnerErrorOrABadReportEndsTheSweep) {
  StressSweepOptions o;
  o.fleet.out = (fs::path(::testing::TempDir()) / "stress_sweep_error").string();
  o.values = {1};
  auto stopped = RunStressSweep(o, [](const FleetSpec&, int, int) -> StatusOr<nlohmann::json> { return FailedPreconditionError("interrupted"); });
  EXPECT_EQ(stopped.status().code(), StatusCode::kFailedPrecondition);
  auto bad = RunStressSweep(o, [](const FleetSpec&, int, int) -> StatusOr<nlohmann::json> { return nlohmann::json::array(); });
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(fs::exists(fs::path(o.fleet.out) / "stress.json"));
  o.values = {1, 2001};
  auto out_of_range = RunStressSweep(o, [](const FleetSpec&, int, int) -> StatusOr<nlohmann::json> { return nlohmann::json::object(); });
  EXPECT_NE(out_of_range.status().message().find("values must be in [0, 2000], got 2001"), std::string::npos) << out_of_range.status();
  o.values = {1};
  o.methods = {"output", "telepathy"};
  auto unknown = RunStressSweep(o, [](const FleetSpec&, int, int) -> StatusOr<nlohmann::json> { return nlohmann::json::object(); });
  EXPECT_NE(unknown.status().message().find("got 'telepathy'"), std::string::npos) << unknown.status();
}

}  // namespace
}  // namespace v2v::vehicle
