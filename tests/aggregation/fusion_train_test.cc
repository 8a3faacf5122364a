// The fusion training stages and study commands, end to end on a few examples: a stopped
// v2vnet run resumes to the same weights (also with a weight average shipped), the delay
// stage changes only the delay compensation, the senders' z can be the codec's decoded ones,
// the joint stage trains the backbone too, and every `v2v eval --study` runs and writes its
// JSON, table and plot (also with a joint model).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "aggregation/fused_pnp.h"
#include "tests/cli_run.h"
#include "aggregation/train/v2vnet_trainer.h"

namespace v2v::aggregation {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  fs::path d = fs::path(::testing::TempDir()) / ("v2v_fusion_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

FusionTrainOptions Tiny(const fs::path& dir) {
  FusionTrainOptions o;
  o.out_dir = dir.string();
  o.backbone_weights = V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt";
  o.steps = 4;
  o.batch = 2;
  o.threads = 1;
  o.cache_examples = 3;
  o.frames_per_snippet = 3;
  o.checkpoint_every = 1000;
  return o;
}

// o's run into `dir` as two runs: stopped after 2 steps, then resumed to the end.
void TrainInTwoRuns(const sim::SimConfig& c, FusionTrainOptions o, const fs::path& dir) {
  o.out_dir = dir.string();
  o.max_steps_this_run = 2;
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), o).ok());
  o.max_steps_this_run = 0;
  o.resume = true;
  const auto r = TrainFusion(c, perception::BevGrid(), o);
  ASSERT_TRUE(r.ok()) << r.status();
}

// A model file's parameters by name (empty, and a test failure, if it does not load).
template <typename Model>
std::map<std::string, torch::Tensor> ParamsOf(const StatusOr<Model>& m) {
  EXPECT_TRUE(m.ok()) << m.status().message();
  std::map<std::string, torch::Tensor> out;
  if (!m.ok()) return out;
  for (const auto& p : (*m)->named_parameters(true)) out[p.key()] = p.value().clone();
  return out;
}
std::map<std::string, torch::Tensor> Params(const std::string& path) { return ParamsOf(LoadFusedPnp(path, perception::BevGrid())); }
std::map<std::string, torch::Tensor> SingleParams(const std::string& path) {
  return ParamsOf(perception::LoadPnpNet(path, perception::BevGrid()));
}

TEST(FusionTrainTest, AStoppedRunResumesToTheSameWeights) {
  const fs::path straight = TempDir("straight"), split = TempDir("split");
  const sim::SimConfig c;
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), Tiny(straight)).ok());
  FusionTrainOptions o = Tiny(split);
  o.max_steps_this_run = 2;
  auto first = TrainFusion(c, perception::BevGrid(), o);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_FALSE(first->finished);
  o.max_steps_this_run = 0;
  o.resume = true;
  auto second = TrainFusion(c, perception::BevGrid(), o);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->steps_done, 4);
  const auto a = Params((straight / "model.pt").string()), b = Params((split / "model.pt").string());
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (const auto& [k, v] : a) EXPECT_TRUE(torch::allclose(v, b.at(k), 1e-5, 1e-6)) << k;
  fs::remove_all(straight);
  fs::remove_all(split);
}

TEST(FusionTrainTest, WeightAverageIsShippedAndResumesExactly) {
  const fs::path raw = TempDir("raw"), straight = TempDir("ema"), split = TempDir("ema_split");
  const sim::SimConfig c;
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), Tiny(raw)).ok());
  FusionTrainOptions o = Tiny(straight);
  o.weight_ema = 0.5;
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), o).ok());
  o.out_dir = split.string();
  o.max_steps_this_run = 2;
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), o).ok());
  o.max_steps_this_run = 0;
  o.resume = true;
  auto resumed = TrainFusion(c, perception::BevGrid(), o);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  const auto last = Params((raw / "model.pt").string()), a = Params((straight / "model.pt").string()),
             b = Params((split / "model.pt").string());
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  double moved = 0;  // the average lags the same run's last weights
  for (const auto& [k, v] : a) {
    EXPECT_TRUE(torch::allclose(v, b.at(k), 1e-5, 1e-6)) << k;
    moved = std::max(moved, (v - last.at(k)).abs().max().item<double>());
  }
  EXPECT_GT(moved, 1e-5);
  const auto kept = Params((straight / "model_last.pt").string());  // the last weights, beside it
  for (const auto& [k, v] : last) EXPECT_TRUE(torch::allclose(v, kept.at(k), 1e-5, 1e-6)) << k;
  // A checkpoint written without the average cannot continue one.
  FusionTrainOptions r = Tiny(raw);
  r.weight_ema = 0.5;
  r.resume = true;
  r.steps = 6;
  const auto refused = TrainFusion(c, perception::BevGrid(), r);
  EXPECT_FALSE(refused.ok());
  for (const auto& d : {raw, straight, split}) fs::remove_all(d);
}

// LiDAR Fusion's detector: the single-vehicle network fine-tuned on merged sweeps, shipped
// in the single-vehicle format; a stopped run resumes to the same weights; --init refused.
TEST(FusionTrainTest, LidarStageFineTunesTheSingleVehicleNetworkOnMergedSweeps) {
  const fs::path straight = TempDir("lidar"), split = TempDir("lidar_split");
  const sim::SimConfig c;
  FusionTrainOptions o = Tiny(straight);
  o.stage = "lidar";
  auto r = TrainFusion(c, perception::BevGrid(), o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->mean_senders, 0.0) << "some examples merge senders";
  TrainInTwoRuns(c, o, split);
  const auto before = SingleParams(o.backbone_weights), a = SingleParams((straight / "model.pt").string()),
             b = SingleParams((split / "model.pt").string());
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), before.size());
  double moved_backbone = 0, moved_head = 0;
  for (const auto& [k, v] : a) {
    EXPECT_TRUE(torch::allclose(v, b.at(k), 1e-5, 1e-6)) << k;
    const double d = (v - before.at(k)).abs().max().item<double>();
    double& moved = k.rfind("backbone", 0) == 0 ? moved_backbone : moved_head;
    moved = std::max(moved, d);
  }
  EXPECT_GT(moved_backbone, 0.0) << "the backbone trains";
  EXPECT_GT(moved_head, 0.0) << "the output network trains";
  FusionTrainOptions bad = Tiny(straight);
  bad.stage = "lidar";
  bad.init = (straight / "model.pt").string();
  EXPECT_FALSE(TrainFusion(c, perception::BevGrid(), bad).ok());
  fs::remove_all(straight);
  fs::remove_all(split);
}

TEST(FusionTrainTest, DelayStageTrainsOnlyTheDelayCompensation) {
  const fs::path base = TempDir("base"), delay = TempDir("delay");
  const sim::SimConfig c;
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), Tiny(base)).ok());
  FusionTrainOptions o = Tiny(delay);
  o.stage = "delay";
  o.init = (base / "model.pt").string();
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), o).ok());
  const auto a = Params(o.init), b = Params((delay / "model.pt").string());
  int changed_delay = 0;
  for (const auto& [k, v] : a) {
    const bool same = torch::equal(v, b.at(k));
    if (k.rfind("v2vnet.delay.", 0) == 0) changed_delay += same ? 0 : 1;
    else EXPECT_TRUE(same) << k << " changed in the delay stage";
  }
  EXPECT_GT(changed_delay, 0);
  // Without --init it is a clear error.
  o.init.clear();
  EXPECT_FALSE(TrainFusion(c, perception::BevGrid(), o).ok());
  fs::remove_all(base);
  fs::remove_all(delay);
}

// `--sender-codec`: the cached senders' z are the codec's decoded ones (here all of them, in
// its one-packet sparse form), so the same run trains to other weights; a share of 0 codes
// none (the raw run's weights exactly); a stopped coded run resumes to the same weights (the
// coded cache is rebuilt bit for bit); stages whose cache holds no z refuse it.
TEST(FusionTrainTest, SendersThroughTheCodecAreWhatTheAggregationFuses) {
  const fs::path raw = TempDir("codec_raw"), none = TempDir("codec_none"), coded = TempDir("codec_all"),
                 split = TempDir("codec_split");
  const sim::SimConfig c;
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), Tiny(raw)).ok());
  FusionTrainOptions o = Tiny(none);
  o.sender_codec = V2V_SOURCE_DIR "/deploy/models/codec/model.pt";
  o.sender_codec_budget = 1398;
  o.sender_codec_share = 0;
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), o).ok());
  o.sender_codec_share = 1;
  o.out_dir = coded.string();
  auto straight = TrainFusion(c, perception::BevGrid(), o);
  ASSERT_TRUE(straight.ok()) << straight.status();
  ASSERT_GT(straight->mean_senders, 0);
  TrainInTwoRuns(c, o, split);
  const auto a = Params((raw / "model.pt").string()), n = Params((none / "model.pt").string()),
             b = Params((coded / "model.pt").string()), r = Params((split / "model.pt").string());
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  double moved = 0;
  for (const auto& [k, v] : a) {
    EXPECT_TRUE(torch::equal(v, n.at(k))) << k;
    EXPECT_TRUE(torch::allclose(b.at(k), r.at(k), 1e-5, 1e-6)) << k;
    moved = std::max(moved, (v - b.at(k)).abs().max().item<double>());
  }
  EXPECT_GT(moved, 1e-6);
  FusionTrainOptions bad = Tiny(split);
  bad.sender_codec = o.sender_codec;
  bad.stage = "joint";
  bad.init = (raw / "model.pt").string();
  EXPECT_FALSE(TrainFusion(c, perception::BevGrid(), bad).ok());
  bad = Tiny(split);
  bad.sender_codec = o.sender_codec;
  bad.sender_codec_share = 1.5;
  EXPECT_FALSE(TrainFusion(c, perception::BevGrid(), bad).ok());
  bad.sender_codec_share = 0.5;
  bad.sender_codec = (raw / "no_such_codec.pt").string();
  EXPECT_FALSE(TrainFusion(c, perception::BevGrid(), bad).ok());
  for (const auto& d : {raw, none, coded, split}) fs::remove_all(d);
}

// `--stage v2vnet --init`: a model trained without the sender geometry is the start of one
// with it (shared weights copied, the geometry at zero); another config is refused.
TEST(FusionTrainTest, WarmStartAddsTheSenderGeometry) {
  const fs::path base = TempDir("plain"), warm = TempDir("warm");
  const sim::SimConfig c;
  FusionTrainOptions b = Tiny(base);
  b.sender_geometry = false;
  ASSERT_TRUE(TrainFusion(c, perception::BevGrid(), b).ok());
  FusionTrainOptions o = Tiny(warm);
  o.init = (base / "model.pt").string();
  o.steps = 1;
  o.lr = 1e-12;  // one negligible step: the saved model is the warm start itself
  ASSERT_TRUE(o.sender_geometry);
  auto r = TrainFusion(c, perception::BevGrid(), o);
  ASSERT_TRUE(r.ok()) << r.status();
  const auto a = Params(o.init), w = Params((warm / "model.pt").string());
  EXPECT_EQ(w.size(), a.size() + 3);  // steer_cos, steer_sin, from_offset
  for (const auto& [k, v] : a) EXPECT_TRUE(torch::allclose(v, w.at(k), 1e-5, 1e-6)) << k;
  EXPECT_LT(w.at("v2vnet.message.steer_cos").abs().max().item<double>(), 1e-6);
  o.message_channels = 32;
  o.out_dir = (warm / "other").string();
  const auto other = TrainFusion(c, perception::BevGrid(), o);
  EXPECT_EQ(other.status().code(), StatusCode::kInvalidArgument);
  fs::remove_all(base);
  fs::remove_all(warm);
}

// `--stage joint`: backbone, aggregation and output network all train, starting from the
// v2vnet model and the single-vehicle backbone; it resumes like the others; the model file
// carries the backbone, backbone.pt is the same backbone in the single-vehicle format, and
// the delay stage continues a joint model with its backbone frozen.
TEST(FusionTrainTest, JointStageFineTunesTheBackboneToo) {
  const fs::path base = TempDir("jbase"), joint = TempDir("joint"), split = TempDir("jsplit"), delay = TempDir("jdelay");
  const sim::SimConfig c;
  const perception::BevGrid g;
  ASSERT_TRUE(TrainFusion(c, g, Tiny(base)).ok());
  FusionTrainOptions o = Tiny(joint);
  o.stage = "joint";
  o.init = (base / "model.pt").string();
  o.steps = 2;
  auto r = TrainFusion(c, g, o);
  ASSERT_TRUE(r.ok()) << r.status();
  const auto before = Params(o.init), after = Params((joint / "model.pt").string());
  auto single = perception::LoadPnpNet(o.backbone_weights, g);
  ASSERT_TRUE(single.ok());
  int backbone_params = 0, backbone_changed = 0, other_changed = 0;
  for (const auto& p : (*single)->backbone->named_parameters(true)) {
    ++backbone_params;
    backbone_changed += torch::equal(p.value(), after.at("backbone." + p.key())) ? 0 : 1;
  }
  for (const auto& [k, v] : before) other_changed += torch::equal(v, after.at(k)) ? 0 : 1;
  EXPECT_EQ(after.size(), before.size() + static_cast<size_t>(backbone_params));
  EXPECT_GT(backbone_changed, 0);
  EXPECT_GT(other_changed, 0);
  // backbone.pt: the joint backbone (and head) in the single-vehicle format.
  auto as_single = perception::LoadPnpNet((joint / "backbone.pt").string(), g);
  ASSERT_TRUE(as_single.ok()) << as_single.status();
  for (const auto& p : (*as_single)->backbone->named_parameters(true))
    EXPECT_TRUE(torch::equal(p.value(), after.at("backbone." + p.key()))) << p.key();
  // Stopped after one step and resumed: the same weights as straight through.
  o.out_dir = split.string();
  o.max_steps_this_run = 1;
  ASSERT_TRUE(TrainFusion(c, g, o).ok());
  o.max_steps_this_run = 0;
  o.resume = true;
  ASSERT_TRUE(TrainFusion(c, g, o).ok());
  const auto resumed = Params((split / "model.pt").string());
  for (const auto& [k, v] : after) EXPECT_TRUE(torch::allclose(v, resumed.at(k), 1e-5, 1e-6)) << k;
  // The delay stage keeps the joint backbone (frozen) and trains only the compensation.
  FusionTrainOptions d = Tiny(delay);
  d.stage = "delay";
  d.init = (joint / "model.pt").string();
  ASSERT_TRUE(TrainFusion(c, g, d).ok());
  const auto delayed = Params((delay / "model.pt").string());
  ASSERT_EQ(delayed.size(), after.size());
  for (const auto& [k, v] : after)
    if (k.rfind("v2vnet.delay.", 0) != 0) {
      EXPECT_TRUE(torch::equal(v, delayed.at(k))) << k;
    }
  // The v2vnet stage continues a joint model with its backbone frozen (the cache's z).
  FusionTrainOptions v = Tiny(delay / "v");
  v.init = d.init;
  v.box_beta = 0.1;
  ASSERT_TRUE(TrainFusion(c, g, v).ok());
  const auto continued = Params((delay / "v" / "model.pt").string());
  ASSERT_EQ(continued.size(), after.size());
  int head_changed = 0;
  for (const auto& [k, val] : after) {
    if (k.rfind("backbone.", 0) == 0) {
      EXPECT_TRUE(torch::equal(val, continued.at(k))) << k;
    }
    if (k.rfind("head.", 0) == 0) head_changed += torch::equal(val, continued.at(k)) ? 0 : 1;
  }
  EXPECT_GT(head_changed, 0);
  // ... also with another number of rounds (they share their weights).
  v.out_dir = (delay / "v1").string();
  v.rounds = 1;
  ASSERT_TRUE(TrainFusion(c, g, v).ok());
  const auto one_round = LoadFusedPnp((delay / "v1" / "model.pt").string(), g);
  ASSERT_TRUE(one_round.ok()) << one_round.status();
  EXPECT_EQ((*one_round)->v2vnet->config.rounds, 1);
  EXPECT_EQ(Params((delay / "v1" / "model.pt").string()).size(), after.size());
  // Evaluation takes V2VNet's z from the joint backbone, baselines from the single one.
  const testing_support::CliRun e = testing_support::V2v(
      "eval --snippets 1 --frame-stride 300 --threads 1 --method nofusion,v2vnet,v2vnet+codec,mixed --backbone " V2V_SOURCE_DIR
      "/deploy/models/pretrain/model.pt --codec-weights " V2V_SOURCE_DIR
      "/deploy/models/codec/model.pt --fusion-weights " + (delay / "model.pt").string() + " --out " + (delay / "eval.json").string());
  EXPECT_EQ(e.code, 0) << e.output;
  for (const fs::path& p : {base, joint, split, delay}) fs::remove_all(p);
}

using testing_support::CliRun;
using testing_support::V2v;

TEST(FusionTrainTest, EveryStudyRunsEndToEndOnATinySplit) {
  const fs::path dir = TempDir("studies");
  ASSERT_TRUE(TrainFusion(sim::SimConfig(), perception::BevGrid(), Tiny(dir)).ok());
  // The tiny V2VNet has no backbone of its own: it was trained on the pretrained one's z.
  const std::string without_lidar = "eval --snippets 1 --frame-stride 300 --threads 1 --backbone " V2V_SOURCE_DIR
                                    "/deploy/models/pretrain/model.pt --v2vnet-backbone " V2V_SOURCE_DIR
                                    "/deploy/models/pretrain/model.pt --codec-weights " V2V_SOURCE_DIR
                                    "/deploy/models/codec/model.pt --fusion-weights " + (dir / "model.pt").string() +
                                    " --study-dir " + (dir / "out").string();
  const std::string common = without_lidar + " --lidar-weights " V2V_SOURCE_DIR "/deploy/models/lidar/model.pt";
  for (const std::string study : {"table1", "visibility", "delay", "pose-noise", "density", "compression", "mixed"}) {
    const CliRun r = V2v(common + " --study " + study);
    ASSERT_EQ(r.code, 0) << study << ":\n" << r.output;
    for (const char* ext : {".json", ".md", ".png"}) EXPECT_TRUE(fs::exists(dir / "out" / (study + ext))) << study << ext;
    std::ifstream in(dir / "out" / (study + ".json"));
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << study;
  }
  std::ifstream in(dir / "out" / "table1.json");
  const nlohmann::json t = nlohmann::json::parse(in);
  ASSERT_EQ(t["methods"].size(), 5u);
  for (const auto& m : t["methods"]) {
    EXPECT_GT(m["num_ground_truth"].get<int>(), 0) << m["method"];
    EXPECT_LE(m["ap50"].get<double>(), 100);
  }
  // Each fusion method against each baseline, and the codec against raw z, three metrics
  // each, with ordered intervals.
  ASSERT_EQ(t["paired_differences"].size(), 2u * 3u * 3u + 3u);
  for (const auto& d : t["paired_differences"]) {
    EXPECT_TRUE(d["method"] == "v2vnet" || d["method"] == "v2vnet+codec") << d;
    const bool codec_cost = d["method"] == "v2vnet+codec" && d["baseline"] == "v2vnet";
    EXPECT_TRUE(codec_cost || d["baseline"] == "nofusion" || d["baseline"] == "output" || d["baseline"] == "lidar") << d;
    EXPECT_LE(d["ci95"][0].get<double>(), d["ci95"][1].get<double>()) << d;
  }
  std::ifstream md(dir / "out" / "table1.md");
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("| v2vnet+codec - output |"), std::string::npos) << table;
  EXPECT_GT(t["methods"][2]["bytes_per_message"].get<double>(), t["methods"][4]["bytes_per_message"].get<double>())
      << "Draco LiDAR messages are larger than learned-coded features";
  // Bad input is a clear error: unknown method, missing weights.
  EXPECT_NE(V2v(common + " --method v2vnet,bogus").code, 0);
  const CliRun no_lidar = V2v(without_lidar + " --method lidar --lidar-weights /nonexistent_lidar.pt");
  EXPECT_NE(no_lidar.code, 0);
  EXPECT_NE(no_lidar.output.find("nonexistent_lidar"), std::string::npos) << no_lidar.output;
  const CliRun missing = V2v("eval --snippets 1 --frame-stride 300 --method v2vnet --backbone " V2V_SOURCE_DIR
                                 "/deploy/models/pretrain/model.pt --fusion-weights /nonexistent.pt");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.output.find("nonexistent"), std::string::npos) << missing.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace v2v::aggregation
