// The v2v binary as a user meets it: exit codes, messages, files written or not.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/cli_run.h"

namespace {

namespace fs = std::filesystem;

using v2v::testing_support::CliRun;
using v2v::testing_support::V2v;

fs::path TempDir(const std::string& name) {
  fs::path d = fs::path(testing::TempDir()) / ("v2v_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(CliTest, HelpListsSubcommands) {
  const CliRun r = V2v("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("sim"), std::string::npos);
  EXPECT_NE(r.output.find("bench"), std::string::npos);
  const CliRun s = V2v("sim --help");
  EXPECT_EQ(s.code, 0);
  for (const char* sub : {"index", "render", "stats", "export", "config"}) EXPECT_NE(s.output.find(sub), std::string::npos);
}

TEST(CliTest, UnknownOptionOrMissingSubcommandFails) {
  EXPECT_NE(V2v("sim render --bogus 3").code, 0);
  EXPECT_NE(V2v("").code, 0);
  EXPECT_NE(V2v("sim index --split nowhere --out x.json").code, 0);
}

// Flags made from settings parse as their old hand-written options did: a setting that
// defaults to true takes a value, an id list may be given as a list or repeated.
TEST(CliTest, SettingFlagsTakeTheirValues) {
  for (const char* args : {"train --sender-geometry false --threads 99", "train --sender-geometry true --threads 99"}) {
    const CliRun r = V2v(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.output.find("Value 99 not in range"), std::string::npos) << args << ": parsed up to the bad --threads: " << r.output;
  }
  const CliRun repeated = V2v("replay --exclude 1 --exclude 2 --dry-run " + std::string(V2V_SOURCE_DIR) + "/README.md");
  EXPECT_NE(repeated.output.find("not an MCAP file"), std::string::npos) << "the flags parsed: " << repeated.output;
  EXPECT_NE(V2v("replay --exclude 1,x --dry-run " + std::string(V2V_SOURCE_DIR) + "/README.md").output.find("bad vehicle id"),
            std::string::npos);
}

TEST(CliTest, OutOfRangeFrameIsAClearError) {
  const CliRun r = V2v("sim render --frame 999 --out /tmp/never.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("--frame must be in [0, 250), got 999"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists("/tmp/never.png"));
}

TEST(CliTest, BadConfigValueNamesTheKey) {
  const fs::path d = TempDir("config");
  std::ofstream(d / "bad.json") << R"({"sim": {"lidar": {"beams": 0}}})";
  const CliRun r = V2v("--config " + (d / "bad.json").string() + " sim config");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("sim.lidar.beams must be in [1, 256], got 0"), std::string::npos) << r.output;
  EXPECT_NE(V2v("--config /nonexistent.json sim config").code, 0);
  fs::remove_all(d);
}

// The config's perception section picks the grid; weights trained on another one are refused.
TEST(CliTest, GridConfigIsValidatedAndCheckedAgainstTheWeights) {
  const fs::path d = TempDir("grid");
  std::ofstream(d / "typo.json") << R"({"preception": {}})";
  CliRun r = V2v("--config " + (d / "typo.json").string() + " sim config");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("config: unknown key preception"), std::string::npos) << r.output;
  std::ofstream(d / "bad.json") << R"({"perception": {"grid": {"cell_m": 0.3}}})";
  r = V2v("--config " + (d / "bad.json").string() + " eval --snippets 1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("perception.grid.cell_m must divide the region"), std::string::npos) << r.output;
  std::ofstream(d / "fine.json") << R"({"perception": {"grid": {"cell_m": 0.4}}})";
  r = V2v("--config " + (d / "fine.json").string() + " sim config");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("\"cell_m\": 0.4"), std::string::npos) << r.output;
  r = V2v("--config " + (d / "fine.json").string() + " eval --snippets 1 --weights " V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("was trained on another BEV grid (0.5 m cells"), std::string::npos) << r.output;
  fs::remove_all(d);
}

// eval's dump in the scoring format gives v2v score exactly eval's numbers.
TEST(CliTest, EvalDumpScoresToTheSameMetrics) {
  const fs::path d = TempDir("dump");
  CliRun r = V2v("eval --method nofusion --snippets 1 --frame-stride 100 --threads 1 --weights " V2V_SOURCE_DIR
                 "/deploy/models/pretrain/model.pt --out " + (d / "eval.json").string() + " --dump-scoring " + (d / "scoring").string());
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::exists(d / "scoring" / "gt.json"));
  r = V2v("score --gt " + (d / "scoring" / "gt.json").string() + " --det " + (d / "scoring" / "nofusion_det.json").string() +
          " --json " + (d / "score.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  auto read = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  auto number = [](const std::string& text, const std::string& key) {
    const size_t at = text.find("\"" + key + "\":");
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + key.size() + 3));
  };
  const std::string e = read(d / "eval.json"), s = read(d / "score.json");
  for (const char* key : {"ap50", "ap70", "tcr_percent", "num_detections", "num_ground_truth"}) {
    EXPECT_GE(number(e, key), 0) << key;
    EXPECT_EQ(number(e, key), number(s, key)) << key;
  }
  // A fixed threshold keeps fewer detections.
  r = V2v("score --min-score 0.5 --gt " + (d / "scoring" / "gt.json").string() + " --det " +
          (d / "scoring" / "nofusion_det.json").string() + " --json " + (d / "score05.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_LT(number(read(d / "score05.json"), "num_detections"), number(s, "num_detections"));
  fs::remove_all(d);
}

// --calibrate-int8 with No Fusion alone writes the calibration (its own evaluator, which
// observes no head, once took the flag and wrote nothing), tied to the single-vehicle
// network; --weights there is refused, since the calibration is of --backbone.
TEST(CliTest, EvalCalibratesNoFusionsOutputNetwork) {
  const fs::path d = TempDir("calibrate");
  const fs::path cal = d / "model.int8.json";
  CliRun r = V2v("eval --method nofusion --split val --snippets 1 --frame-stride 100 --threads 1 --calibrate-int8 " + cal.string());
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::exists(cal)) << r.output;
  std::ifstream in(cal);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NE(j.dump().find("pretrain_box/model.pt"), std::string::npos) << j.dump();
  EXPECT_NE(j.dump().find("--method nofusion"), std::string::npos) << j.dump();
  r = V2v("eval --method nofusion --snippets 1 --weights " V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt --calibrate-int8 " +
          (d / "other.int8.json").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--backbone, not --weights"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "other.int8.json"));
  fs::remove_all(d);
}

// `bench fusion --compare-weights`: both models timed per sender count in the same run; a
// missing file is an error before any work.
TEST(CliTest, BenchFusionComparesTwoModelsInOneRun) {
  const fs::path d = TempDir("bench_fusion");
  const std::string common = "bench fusion --reps 1 --backbone " V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt --fusion-weights " V2V_SOURCE_DIR
                             "/deploy/models/delay/model.pt";
  CliRun r = V2v(common + " --compare-weights " V2V_SOURCE_DIR "/deploy/models/v2vnet/model.pt --out " + (d / "f.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("these / --compare-weights"), std::string::npos) << r.output;
  std::ifstream in(d / "f.json");
  const std::string j((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(j.find("\"ms_aggregation_compare\""), std::string::npos);
  EXPECT_NE(j.find("\"senders\": 6"), std::string::npos) << j.substr(0, 400);
  r = V2v(common + " --compare-weights /nonexistent.pt --out " + (d / "g.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("weights not found: /nonexistent.pt"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "g.json"));
  fs::remove_all(d);
}

// `bench vehicle`: one vehicle's sweep per stage on real frames, with its host named; a
// method it cannot time is an error before any work.
TEST(CliTest, BenchVehicleReportsEveryStageAndItsHost) {
  const fs::path d = TempDir("bench_vehicle");
  CliRun r = V2v("bench vehicle --frames 1 --reps 2 --out " + (d / "v.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("budget 50 ms per sweep on one core"), std::string::npos) << r.output;
  std::ifstream in(d / "v.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "v2vnet+codec");
  EXPECT_EQ(j["sweeps"], 2);
  EXPECT_GT(j["mean_senders"].get<double>(), 0);
  for (const char* s : {"voxelize", "backbone", "encode", "decode", "aggregate", "head"}) {
    ASSERT_TRUE(j["stages"].contains(s)) << s;
    EXPECT_GT(j["stages"][s]["p50"].get<double>(), 0) << s;
  }
  EXPECT_GE(j["total_ms_p95"].get<double>(), j["total_ms_p50"].get<double>());
  EXPECT_FALSE(j["host"]["cpu"].get<std::string>().empty());
  EXPECT_GT(j["mean_message_bytes"].get<double>(), 0);
  // The default precision is auto; a bf16 run times the fp32 path beside it, stage by stage.
  const std::string precision = j["precision"];
  ASSERT_TRUE(precision == "fp32" || precision == "bf16") << precision;
  EXPECT_EQ(j.contains("fp32_same_run"), precision == "bf16");
  if (precision == "bf16") {
    EXPECT_GT(j["fp32_same_run"]["stages"]["head"]["p50"].get<double>(), 0);
    EXPECT_GT(j["fp32_same_run"]["speedup_p50"].get<double>(), 0);
    EXPECT_NE(r.output.find("fp32 / this"), std::string::npos) << r.output;
  }
  r = V2v("bench vehicle --precision fp16 --out ''");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--precision"), std::string::npos) << r.output;
  r = V2v("eval --method nofusion --precision bf16 --snippets 1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("name another method too"), std::string::npos) << r.output;
  // int8 heads (the shipped V2VNet's calibration lies beside its weights), timed against fp32.
  r = V2v("bench vehicle --frames 1 --reps 2 --precision int8 --baseline fp32 --out " + (d / "q.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  {
    std::ifstream qin(d / "q.json");
    const nlohmann::json q = nlohmann::json::parse(qin);
    EXPECT_EQ(q["precision"], "int8");
    EXPECT_GT(q["fp32_same_run"]["stages"]["head"]["p50"].get<double>(), 0);
  }
  // The single-vehicle network's calibration lies beside it too: Output Fusion runs at int8.
  r = V2v("bench vehicle --method output --frames 1 --reps 1 --precision int8 --out " + (d / "s.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "s.json"));
  // A method whose network has no calibration is a clear error at int8, before any work.
  r = V2v("bench vehicle --method output --backbone " V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt --precision int8 --out " +
          (d / "o.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no int8 calibration"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "o.json"));
  r = V2v("bench vehicle --method mixed --out " + (d / "m.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("time one method, not mixed"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "m.json"));
  fs::remove_all(d);
}

// --accuracy-split adds the coded V2VNet's AP loss against raw z, with its interval, on the
// same frames; a split that does not exist is refused before the bench runs.
TEST(CliTest, BenchCodecReportsTheCodedV2VNetsAccuracyLoss) {
  const fs::path d = TempDir("bench_codec_accuracy");
  CliRun r = V2v("bench codec --snippets 1 --frame-stride 300 --accuracy-split nonsense --out " + (d / "x.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.output.find("bytes/message"), std::string::npos) << "it ran\n" << r.output;
  r = V2v("bench codec --snippets 1 --frame-stride 300 --accuracy-split val --accuracy-snippets 1 --out " + (d / "a.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("accuracy, val"), std::string::npos) << r.output;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "a.json"));
  const nlohmann::json& a = j.at("accuracy");
  EXPECT_EQ(a.at("split"), "val");
  EXPECT_GT(a.at("frames").get<int>(), 0);
  EXPECT_EQ(a.at("codec_budget_bytes").get<int>(), 1398);
  EXPECT_LE(a.at("coded").at("bytes_p99").get<double>(), 1398);
  for (const char* metric : {"ap50", "ap70", "l2_3s"}) {
    const nlohmann::json& l = a.at("loss").at(metric);
    const double observed = l.at("observed").get<double>();
    EXPECT_LE(l.at("ci95")[0].get<double>(), l.at("ci95")[1].get<double>()) << metric;
    if (std::string(metric) != "l2_3s") {
      EXPECT_NEAR(observed, a.at("coded").at(metric).get<double>() - a.at("raw_z").at(metric).get<double>(), 1e-6) << metric;
    }
  }
  fs::remove_all(d);
}

// A report that could not be written is refused before the bench runs (the default --out,
// docs/bench/..., is relative to the repository root; this test runs in the build tree).
TEST(CliTest, ABenchReportThatCannotBeWrittenIsRefusedBeforeTheBenchRuns) {
  ASSERT_FALSE(fs::exists("docs/bench"));
  for (const char* cmd : {"bench vehicle --frames 1 --reps 1", "bench vehicle --out /nonexistent-dir/v.json",
                                 "bench perception --frames 1", "bench codec"}) {
    const CliRun r = V2v(cmd);
    EXPECT_EQ(r.code, 1) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("pass --out FILE, or --out '' for none"), std::string::npos) << cmd << "\n" << r.output;
    EXPECT_EQ(r.output.find("p50"), std::string::npos) << cmd << ": it ran\n" << r.output;
  }
  const fs::path d = TempDir("bench_out_dir");
  const CliRun r = V2v("bench vehicle --out " + d.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("is a directory"), std::string::npos) << r.output;
  fs::remove_all(d);
}

// The default weights (deploy/models/...) are found from any working directory — this test
// runs in the build tree — and --models-dir (or $V2V_MODELS_DIR) is looked in first.
TEST(CliTest, ShippedWeightsAreFoundFromAnyWorkingDirectory) {
  ASSERT_FALSE(fs::exists("deploy/models"));
  CliRun r = V2v("bench vehicle --method nofusion --frames 1 --reps 1 --out ''");
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path d = TempDir("models_dir");
  fs::create_directories(d / "pretrain_box");
  std::ofstream(d / "pretrain_box" / "model.pt") << "not a model";
  r = V2v("--models-dir " + d.string() + " bench vehicle --method nofusion --frames 1 --reps 1 --out ''");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find((d / "pretrain_box" / "model.pt").string()), std::string::npos) << r.output;
  r = V2v("--models-dir /nonexistent-models bench vehicle --method nofusion --out ''");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("/nonexistent-models"), std::string::npos) << r.output;
  fs::remove_all(d);
}

TEST(CliTest, UnwritableOutputFailsAndLeavesNothing) {
  const CliRun r = V2v("sim render --sdvs 1 --out /nonexistent-dir/bev.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("cannot write /nonexistent-dir/bev.png"), std::string::npos) << r.output;
}

// Bad fleet/stress options fail before any process starts, naming what is wrong.
TEST(CliTest, FleetAndStressOptionErrorsAreClear) {
  const fs::path d = TempDir("lambda");
  std::ofstream(d / "manifest.json") << R"({"models": {"1": "lambda_1/model.pt"}})";
  const CliRun lambda = V2v("stress --axis codec-lambda --values 7 --methods v2vnet+codec --lambda-models " + d.string() +
                            " --out " + (d / "out").string());
  EXPECT_EQ(lambda.code, 1);
  EXPECT_NE(lambda.output.find("no model for lambda 7"), std::string::npos) << lambda.output;
  EXPECT_NE(lambda.output.find("have 1"), std::string::npos) << lambda.output;
  const CliRun no_manifest = V2v("stress --axis codec-lambda --values 1 --lambda-models /nonexistent --out " + (d / "o2").string());
  EXPECT_EQ(no_manifest.code, 1);
  EXPECT_NE(no_manifest.output.find("manifest.json"), std::string::npos) << no_manifest.output;
  const CliRun mixed = V2v("fleet --method synthetic --dds mixed --secure " + (d / "pki").string() + " --out " + (d / "o3").string());
  EXPECT_EQ(mixed.code, 1);
  EXPECT_NE(mixed.output.find("--secure needs one vendor"), std::string::npos) << mixed.output;
  EXPECT_FALSE(fs::exists(d / "pki")) << "refused before making a PKI";
  const CliRun ros2_secure = V2v("fleet --method synthetic --ros2-objects --secure " + (d / "pki").string() + " --out " + (d / "o4").string());
  EXPECT_EQ(ros2_secure.code, 1);
  EXPECT_NE(ros2_secure.output.find("--ros2-objects and --secure"), std::string::npos) << ros2_secure.output;
  const CliRun bad_topic = V2v("node --id 1 --ros2-objects perception/objects");
  EXPECT_NE(bad_topic.code, 0);
  EXPECT_NE(bad_topic.output.find("not a ROS 2 topic name"), std::string::npos) << bad_topic.output;
  fs::remove_all(d);
}

// Each fleet run writes its spec to OUT/fleet.json; `v2v fleet --spec` runs it again and
// takes nothing else.
TEST(CliTest, FleetSpecFileRunsTheSameFleetAgain) {
  const fs::path d = TempDir("fleet_spec");
  const std::string out = (d / "run").string();
  const CliRun first = V2v("fleet --method synthetic --sdvs 2 --frames 3 --payload-bytes 2000 --topic-suffix _cli_spec" +
                           std::to_string(::getpid()) + " --out " + out);
  ASSERT_EQ(first.code, 0) << first.output;
  std::ifstream in(out + "/fleet.json");
  const nlohmann::json spec = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(spec.is_discarded());
  EXPECT_EQ(spec.value("payload_bytes", 0), 2000);
  EXPECT_EQ(spec.value("sdvs", 0), 2);
  EXPECT_EQ(spec["pipeline"].value("method", ""), "synthetic");
  fs::copy_file(out + "/fleet.json", d / "spec.json");
  fs::remove_all(out);
  const CliRun again = V2v("fleet --spec " + (d / "spec.json").string());
  ASSERT_EQ(again.code, 0) << again.output;
  std::ifstream in2(out + "/fleet.json");
  EXPECT_EQ(nlohmann::json::parse(in2, nullptr, false), spec) << "the same spec, run again";
  EXPECT_TRUE(fs::exists(out + "/report.json"));
  const CliRun mixed = V2v("fleet --spec " + (d / "spec.json").string() + " --sdvs 3");
  EXPECT_EQ(mixed.code, 1);
  EXPECT_NE(mixed.output.find("drop --sdvs"), std::string::npos) << mixed.output;
  std::ofstream(d / "bad.json") << R"({"sdvs": 2, "pipeline": {"metod": "output"}})";
  const CliRun bad = V2v("fleet --spec " + (d / "bad.json").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find("unknown key pipeline.metod"), std::string::npos) << bad.output;
  fs::remove_all(d);
}

// A node's sensor options: each misuse is a one-line error before anything starts.
TEST(CliTest, NodeSensorMisuseIsAClearError) {
  const fs::path d = TempDir("sensor");
  const std::pair<std::string, std::string> cases[] = {
      {"node --id 1 --sensor dds --epoch-ns 5", "does not apply to --sensor dds"},
      {"node --id 1 --sensor dds --time-scale 0.5", "does not apply to --sensor dds"},
      {"node --id 1 --sensor dds --footprint 4x", "--footprint wants LENGTHxWIDTH"},
      {"node --id 1 --sensor dds --cloud-topic points", "not a ROS 2 topic name"},
      {"node --id 1 --sensor dds --secure " + d.string(), "--sensor dds and --secure"},
      {"node --id 1 --sensor recording", "needs a recording directory (--recording DIR"},
      {"node --id 1 --sensor recording --recording " + d.string(), "sweeps.txt"},
      {"node --id 1 --sensor lidar", "--sensor"},
      {"sim record-sweeps --id 1 --first-frame 2 --past 4 --out " + (d / "r").string(), "do not fit before frame 2"},
  };
  for (const auto& [args, message] : cases) {
    const CliRun r = V2v(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << ": " << r.output;
    EXPECT_EQ(r.output.find("terminate"), std::string::npos) << args << ": " << r.output;
  }
  fs::remove_all(d);
}

// `v2v replay` on what it cannot replay: clear errors, never a crash; --dry-run reports what it would send.
TEST(CliTest, ReplayMisuseIsAClearError) {
  const fs::path d = TempDir("replay");
  std::ofstream(d / "garbage.mcap") << "not an mcap file at all";
  const CliRun rec = V2v("node --id 3 --method synthetic --payload-bytes 500 --frames 2 --epoch-ns 1 --mcap " +
                         (d / "one.mcap").string() + " --topic-suffix _replaycli" + std::to_string(::getpid()));
  ASSERT_EQ(rec.code, 0) << rec.output;
  const std::pair<std::string, std::string> cases[] = {
      {"replay " + (d / "garbage.mcap").string(), "garbage.mcap: mcap:"},
      {"replay " + (d / "missing.mcap").string(), "File does not exist"},
      {"replay --direction sideways " + (d / "one.mcap").string(), "--direction"},
      {"replay --direction received " + (d / "one.mcap").string(), "no received v2v DDS samples"},
      {"replay --time-scale 0 " + (d / "one.mcap").string(), "--time-scale"},
  };
  for (const auto& [args, message] : cases) {
    const CliRun r = V2v(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << ": " << r.output;
    EXPECT_EQ(r.output.find("terminate"), std::string::npos) << args << ": " << r.output;
  }
  // The node sent a FeatureFrame and its fused DetectionFrame per sweep.
  const CliRun dry = V2v("replay --dry-run " + (d / "one.mcap").string());
  ASSERT_EQ(dry.code, 0) << dry.output;
  EXPECT_NE(dry.output.find("\"samples\":4"), std::string::npos) << dry.output;
  fs::remove_all(d);
}

TEST(CliTest, RenderWritesAPng) {
  const fs::path d = TempDir("render");
  const CliRun r = V2v("sim render --sdvs 2 --frame 20 --out " + (d / "bev.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream f(d / "bev.png", std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  fs::remove_all(d);
}

TEST(CliTest, ExportWritesSweepsAndLabelsAndRefusesANonEmptyDirectory) {
  const fs::path d = TempDir("export");
  const fs::path out = d / "frame";
  const CliRun r = V2v("sim export --sdvs 1 --frame 30 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "labels.json"));
  EXPECT_TRUE(fs::exists(out / "config.json"));
  int pcds = 0;
  for (const auto& e : fs::directory_iterator(out)) pcds += e.path().extension() == ".pcd";
  EXPECT_EQ(pcds, 2);
  const CliRun again = V2v("sim export --sdvs 1 --frame 30 --out " + out.string());
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.output.find("exists and is not an empty directory"), std::string::npos);
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path(), out) << "no staging directory left behind";
  fs::remove_all(d);
}

TEST(CliTest, IndexWritesJson) {
  const fs::path d = TempDir("index");
  const CliRun r = V2v("sim index --split val --snippets 1 --out " + (d / "index.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream f(d / "index.json");
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"split\": \"val\""), std::string::npos);
  EXPECT_NE(text.find("\"candidates\""), std::string::npos);
  fs::remove_all(d);
}

TEST(CliTest, ScoreReportsMetricsAndRejectsBadFiles) {
  const fs::path d = TempDir("score");
  std::ofstream(d / "gt.json") << R"({"frames": [{"id": "f", "objects": [{"x": 0, "y": 0, "length": 4, "width": 2, "heading": 0}]}]})";
  std::ofstream(d / "det.json") << R"({"frames": [{"id": "f", "detections": [{"x": 0, "y": 0, "length": 4, "width": 2, "heading": 0, "score": 1}]}]})";
  std::ofstream(d / "bad.json") << R"({"frames": [{"id": "f", "detections": [{"x": "zero"}]}]})";
  const CliRun ok = V2v("score --gt " + (d / "gt.json").string() + " --det " + (d / "det.json").string() + " --plot " +
                        (d / "pr.png").string());
  EXPECT_EQ(ok.code, 0) << ok.output;
  EXPECT_NE(ok.output.find("| 100.0 | 100.0 |"), std::string::npos) << ok.output;
  EXPECT_TRUE(fs::exists(d / "pr.png"));
  const CliRun bad = V2v("score --gt " + (d / "gt.json").string() + " --det " + (d / "bad.json").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find("missing number 'x'"), std::string::npos) << bad.output;
  const CliRun against = V2v("score --gt " + (d / "gt.json").string() + " --det " + (d / "det.json").string() + " --against " +
                             (d / "det.json").string());
  EXPECT_NE(against.code, 0);
  EXPECT_NE(against.output.find("--against requires --mcap"), std::string::npos) << "a pairing needs recordings: " << against.output;
  std::ofstream(d / "not.mcap") << "not an MCAP file";
  const CliRun garbage = V2v("score --mcap " + (d / "not.mcap").string() + " --against " + (d / "not.mcap").string());
  EXPECT_EQ(garbage.code, 1) << garbage.output;
  EXPECT_EQ(garbage.output.find("terminate"), std::string::npos) << garbage.output;
  fs::remove_all(d);
}

}  // namespace
