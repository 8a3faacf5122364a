// The paper's studies without models: each plan's evaluations and their options, and the
// report RunStudy writes from an injected evaluation.
#include "aggregation/train/fusion_study.h"
#include "aggregation/train/fusion_bench.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace v2v::aggregation {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A result per method whose AP@0.7 encodes the run's level, so the report can be checked.
FusionEvalResult FakeResult(const StudyRun& run) {
  FusionEvalResult r;
  r.frames = 3;
  for (const std::string& m : run.options.methods) {
    MethodEval me;
    me.method = m;
    me.all.ap50.ap = 0.9;
    me.all.ap70.ap = 0.5 - run.options.delay_max_s - 0.1 * run.options.sdv_share;
    me.all.ap50.num_ground_truth = me.all.ap70.num_ground_truth = 10;
    me.moving.ap50.ap = 0.5;
    me.moving.ap70.ap = 0.2 - run.options.delay_max_s;
    me.moving.ap50.num_ground_truth = me.moving.ap70.num_ground_truth = 4;
    me.bytes_per_message = m == "lidar" ? 1000.0 * run.options.draco_bits : 500;
    r.methods.push_back(me);
  }
  // One fusion method against one baseline, on all objects and on moving ones.
  for (const char* metric : {"ap50", "ap70", "l2_3s"}) {
    r.paired_differences.push_back({"v2vnet", "output", metric, 1.0, 1.0, 0.5, 1.5});
    r.paired_differences_moving.push_back({"v2vnet", "output", metric, -2.0, -2.0, -3.0, -1.0});
  }
  return r;
}

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("fusion_study_" + name);
  fs::remove_all(d);
  return d;
}

TEST(FusionStudyTest, EveryStudyHasAPlan) {
  const FusionEvalOptions base;
  for (const char* s : kStudies) {
    auto p = PlanStudy(s, base);
    ASSERT_TRUE(p.ok()) << s << ": " << p.status();
    EXPECT_FALSE(p->runs.empty()) << s;
    for (const StudyRun& r : p->runs) EXPECT_FALSE(r.options.methods.empty()) << s;
  }
  auto bad = PlanStudy("table9", base);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
}

TEST(FusionStudyTest, SweepsApplyTheirLevelAndKeepTheRest) {
  FusionEvalOptions base;
  base.snippets = 7;
  base.split = sim::Split::kVal;
  auto delay = PlanStudy("delay", base);
  ASSERT_TRUE(delay.ok());
  ASSERT_EQ(delay->runs.size(), 5u);
  EXPECT_DOUBLE_EQ(delay->runs[2].options.delay_max_s, 0.05);
  EXPECT_DOUBLE_EQ(delay->runs[2].x, 0.05);
  EXPECT_EQ(delay->runs[2].label, "delay 0.05");
  for (const StudyRun& r : delay->runs) {
    EXPECT_EQ(r.options.snippets, 7);
    EXPECT_EQ(r.options.split, sim::Split::kVal);
  }
  auto pose = PlanStudy("pose-noise", base);
  ASSERT_TRUE(pose.ok());
  EXPECT_DOUBLE_EQ(pose->runs[3].options.pose_sigma_m, 0.3);
  EXPECT_DOUBLE_EQ(pose->runs[3].options.heading_sigma_deg, 3.0);
  auto density = PlanStudy("density", base);
  ASSERT_TRUE(density.ok());
  EXPECT_DOUBLE_EQ(density->runs.back().options.sdv_share, 1.0);
  EXPECT_EQ(density->runs[0].options.methods.front(), "nofusion");
  auto compression = PlanStudy("compression", base);
  ASSERT_TRUE(compression.ok());
  ASSERT_EQ(compression->runs.size(), 3u);
  EXPECT_EQ(compression->runs[0].options.methods.size(), 5u);  // every method once
  EXPECT_EQ(compression->runs[1].options.methods, std::vector<std::string>{"lidar"});
  EXPECT_EQ(compression->runs[2].options.draco_bits, 16);
}

TEST(FusionStudyTest, SweepReportHasARowPerLevelAndAFigure) {
  auto plan = PlanStudy("delay", FusionEvalOptions{});
  ASSERT_TRUE(plan.ok());
  const fs::path dir = FreshDir("delay");
  int calls = 0;
  auto md = RunStudy(*plan, [&](const StudyRun& run) -> StatusOr<FusionEvalResult> { ++calls; return FakeResult(run); }, dir.string());
  ASSERT_TRUE(md.ok()) << md.status();
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(Slurp(dir / "delay.md"), *md);
  // Per level: the objects scored, every method, the fusion method against the baseline
  // with its interval; then the same on moving objects only.
  EXPECT_NE(md->find("| 0.1 | 10 | 90.0 / 30.0 | 90.0 / 30.0 | 90.0 / 30.0 | +1.0 [+0.5, +1.5] |"), std::string::npos) << *md;
  EXPECT_NE(md->find("v2vnet - output AP@0.7 [95 %] |"), std::string::npos) << *md;
  const size_t moving = md->find("Moving objects only");
  ASSERT_NE(moving, std::string::npos) << *md;
  EXPECT_NE(md->find("| 0.1 | 4 | 50.0 / 10.0 | 50.0 / 10.0 | 50.0 / 10.0 | -2.0 [-3.0, -1.0] |", moving), std::string::npos) << *md;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir / "delay.json"));
  ASSERT_EQ(j["levels"].size(), 5u);
  EXPECT_DOUBLE_EQ(j["levels"][4]["x"].get<double>(), 0.1);
  EXPECT_TRUE(j["levels"][4]["result"].contains("methods"));
  EXPECT_GT(fs::file_size(dir / "delay.png"), 1000u);

  // Only the delay study scores moving objects apart.
  auto pose = RunStudy(*PlanStudy("pose-noise", FusionEvalOptions{}), FakeResult, FreshDir("pose").string());
  ASSERT_TRUE(pose.ok()) << pose.status();
  EXPECT_EQ(pose->find("Moving objects only"), std::string::npos) << *pose;
  EXPECT_NE(pose->find("| 10 |"), std::string::npos) << *pose;
}

TEST(FusionStudyTest, CompressionReportPlacesLidarAtEachQuantisation) {
  auto plan = PlanStudy("compression", FusionEvalOptions{});
  ASSERT_TRUE(plan.ok());
  const fs::path dir = FreshDir("compression");
  auto md = RunStudy(*plan, [](const StudyRun& run) -> StatusOr<FusionEvalResult> { return FakeResult(run); }, dir.string());
  ASSERT_TRUE(md.ok()) << md.status();
  for (const char* row : {"| lidar (Draco 11 bits) | 11000 |", "| lidar (Draco 14 bits) | 14000 |", "| lidar (Draco 16 bits) | 16000 |",
                          "| v2vnet+codec | 500 |"})
    EXPECT_NE(md->find(row), std::string::npos) << row << "\n" << *md;
  EXPECT_EQ(nlohmann::json::parse(Slurp(dir / "compression.json"))["runs"].size(), 3u);
  EXPECT_GT(fs::file_size(dir / "compression.png"), 1000u);
}

TEST(FusionStudyTest, SingleEvaluationStudiesWriteTheirTable) {
  for (const char* study : {"table1", "visibility", "mixed"}) {
    auto plan = PlanStudy(study, FusionEvalOptions{});
    ASSERT_TRUE(plan.ok());
    ASSERT_EQ(plan->runs.size(), 1u);
    const fs::path dir = FreshDir(study);
    auto md = RunStudy(*plan, [](const StudyRun& run) -> StatusOr<FusionEvalResult> { return FakeResult(run); }, dir.string());
    ASSERT_TRUE(md.ok()) << study << ": " << md.status();
    EXPECT_NE(md->find(std::string(study) == "mixed" ? "| mixed |" : "| v2vnet+codec |"), std::string::npos) << *md;
    EXPECT_EQ(std::string(study) == "visibility", md->find("pts |") != std::string::npos) << *md;
    EXPECT_TRUE(fs::exists(dir / (std::string(study) + ".json")));
    EXPECT_TRUE(fs::exists(dir / (std::string(study) + ".png")));
  }
}

TEST(FusionStudyTest, AFailedEvaluationWritesNothing) {
  auto plan = PlanStudy("density", FusionEvalOptions{});
  ASSERT_TRUE(plan.ok());
  const fs::path dir = FreshDir("failed");
  int calls = 0;
  auto md = RunStudy(*plan, [&](const StudyRun& run) -> StatusOr<FusionEvalResult> {
    if (++calls == 3) return NotFoundError("weights not found");
    return FakeResult(run);
  }, dir.string());
  ASSERT_FALSE(md.ok());
  EXPECT_EQ(md.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(calls, 3);
  EXPECT_FALSE(fs::exists(dir));
}

// `v2v eval` of fusion methods: one evaluation writes the files it is asked for and reports;
// a study of several evaluations refuses one evaluation's files and prints each run's table.
TEST(FusionStudyTest, EvaluateOrStudyReportsOneEvaluationOrRunsTheStudy) {
  const fs::path dir = FreshDir("evaluate_or_study");
  FusionEvalOptions o;
  o.methods = {"output", "v2vnet"};
  EvalOutputs out;
  out.json = (dir / "one.json").string();
  fs::create_directories(dir);
  auto fake = [](const FusionEvalOptions& run, const std::string&) -> StatusOr<FusionEvalResult> { return FakeResult({"", 0, run}); };
  std::vector<std::string> printed;
  auto print = [&](const std::string& t) { printed.push_back(t); };
  auto one = EvaluateOrStudy("", o, out, dir.string(), fake, print);
  ASSERT_TRUE(one.ok()) << one.status();
  EXPECT_NE(one->find("| v2vnet |"), std::string::npos) << *one;
  std::ifstream in(out.json);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["methods"].size(), 2u);
  EXPECT_EQ(j["options"]["split"], "test");
  EXPECT_TRUE(j["options"].contains("output_min_score")) << "every setting recorded";
  auto refused = EvaluateOrStudy("delay", o, out, dir.string(), fake, print);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("are for one evaluation"), std::string::npos);
  auto study = EvaluateOrStudy("delay", o, EvalOutputs{}, dir.string(), fake, print);
  ASSERT_TRUE(study.ok()) << study.status();
  EXPECT_EQ(printed.size(), PlanStudy("delay", o)->runs.size()) << "one table per level";
  EXPECT_TRUE(fs::exists(dir / "delay.md"));
  EXPECT_EQ(EvaluateOrStudy("telepathy", o, EvalOutputs{}, dir.string(), fake, print).status().code(), StatusCode::kInvalidArgument);
}

TEST(FusionStudyTest, MethodListsAreCheckedByName) {
  EXPECT_EQ(*ParseMethodList("output,,v2vnet"), (std::vector<std::string>{"output", "v2vnet"}));
  EXPECT_EQ(ParseMethodList("all")->size(), 5u);
  EXPECT_NE(ParseMethodList("output,zip").status().message().find("unknown method 'zip'"), std::string::npos);
  EXPECT_FALSE(ParseMethodList(",").ok());
}

TEST(FusionBenchReportTest, RowsCarryTheirTotalAgainstNoFusion) {
  FusionBenchResult r;
  r.ms_nofusion_output_network = 8;
  r.ms_nofusion_decode = 2;
  FusionBenchRow row;
  row.senders = 2;
  row.ms_aggregation = 5;
  row.ms_output_network = 8;
  row.ms_decode = 2;
  row.ms_aggregation_whole_map = 9;
  r.rows.push_back(row);
  FusionBenchOptions o;
  o.compare_weights = "other.pt";
  const BenchReport rep = ReportFusionBench(r, o);
  EXPECT_NE(rep.table.find("| 2 | 5.0 | 8.0 | 2.0 | 15.0 | 1.50x | 9.0 | -1.0 / -1.0 |"), std::string::npos) << rep.table;
  const nlohmann::json j = nlohmann::json::parse(rep.json);
  EXPECT_DOUBLE_EQ(j["rows"][0]["ratio_vs_nofusion"].get<double>(), 1.5);
  EXPECT_EQ(j["compare_weights"], "other.pt");
  EXPECT_FALSE(j.contains("host"));
}

}  // namespace
}  // namespace v2v::aggregation
