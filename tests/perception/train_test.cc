// Training, checkpoints and the shipped weights. Small budgets: these run on CI's 2 cores.
#include "perception/train/trainer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "compression/learned/learned_codec.h"
#include "perception/pnp_net.h"
#include "perception/train/codec_trainer.h"

namespace v2v::perception {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  fs::path d = fs::path(::testing::TempDir()) / ("v2v_train_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

torch::Tensor Outputs(const std::string& weights, const torch::Tensor& x) {
  PnpNet net(NetConfig{BevGrid().Channels(), 64});
  torch::serialize::InputArchive in;
  in.load_from(weights);
  net->load(in);
  net->eval();
  torch::NoGradGuard g;
  const HeadOutput o = net->forward(x);
  return torch::cat({o.score_logits, o.box, o.forecast}, 1);
}

TEST(TrainTest, ResumedRunEqualsUninterruptedRunAndCheckpointsRoundTrip) {
  TrainOptions o;
  o.batch = 1;
  o.threads = 1;
  o.checkpoint_every = 1000;
  o.pool_snippets = 2;
  const sim::SimConfig c;
  const fs::path straight = TempDir("straight"), split = TempDir("split");
  o.out_dir = straight.string();
  o.steps = 4;
  ASSERT_TRUE(TrainPretrain(c, BevGrid(), o).ok());
  o.out_dir = split.string();
  o.steps = 4;
  o.max_steps_this_run = 2;  // as if the session stopped half way
  auto first = TrainPretrain(c, BevGrid(), o);
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first->finished);
  EXPECT_EQ(first->steps_done, 2);
  o.max_steps_this_run = 0;
  o.resume = true;
  auto second = TrainPretrain(c, BevGrid(), o);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->steps_done, 4);
  torch::manual_seed(3);
  const torch::Tensor x = torch::rand({1, BevGrid().Channels(), BevGrid().Rows(), BevGrid().Cols()}).gt(0.97).to(torch::kFloat);
  const torch::Tensor a = Outputs((straight / "model.pt").string(), x);
  const torch::Tensor b = Outputs((split / "model.pt").string(), x);
  EXPECT_TRUE(torch::allclose(a, b, 1e-5, 1e-6)) << "max diff " << (a - b).abs().max().item<double>();
  EXPECT_TRUE(torch::equal(a, Outputs((straight / "model.pt").string(), x))) << "loading is deterministic";
  fs::remove_all(straight);
  fs::remove_all(split);
}

// A continuation starts from the given weights, not from random ones: after 2 small steps at
// a low rate it is near the shipped model and far from a fresh run; a missing init fails.
TEST(TrainTest, AContinuationStartsFromItsInit) {
  const std::string shipped = V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt";
  TrainOptions o;
  o.batch = 1;
  o.threads = 1;
  o.checkpoint_every = 1000;
  o.pool_snippets = 1;
  o.steps = 2;
  o.lr = 1e-5;
  o.box_beta = 0.11;
  const sim::SimConfig c;
  const fs::path cont = TempDir("continued"), fresh = TempDir("fresh");
  o.out_dir = cont.string();
  o.init = shipped;
  ASSERT_TRUE(TrainPretrain(c, BevGrid(), o).ok());
  o.out_dir = fresh.string();
  o.init.clear();
  ASSERT_TRUE(TrainPretrain(c, BevGrid(), o).ok());
  torch::manual_seed(4);
  const torch::Tensor x = torch::rand({1, BevGrid().Channels(), BevGrid().Rows(), BevGrid().Cols()}).gt(0.97).to(torch::kFloat);
  const torch::Tensor s = Outputs(shipped, x), a = Outputs((cont / "model.pt").string(), x),
                      b = Outputs((fresh / "model.pt").string(), x);
  const double near = (a - s).abs().mean().item<double>(), far = (b - s).abs().mean().item<double>();
  EXPECT_GT(near, 0.0) << "it trained";
  EXPECT_LT(near * 20, far) << "near " << near << ", fresh " << far;
  o.init = "/nonexistent/model.pt";
  EXPECT_FALSE(TrainPretrain(c, BevGrid(), o).ok());
  fs::remove_all(cont);
  fs::remove_all(fresh);
}

// A tiny network (16 z channels) overfits two frames of one snippet seen from its recording
// vehicle: the loss falls, and AP on exactly those frames reaches 90.
TEST(TrainTest, TinyModelOverfitsTwoFrames) {
  TrainOptions o;
  o.out_dir = TempDir("fit").string();
  o.steps = 400;  // measured: AP@0.5 61.6 after 150 steps, 100 after 300 and 500
  o.batch = 2;
  o.pool_snippets = 1;
  o.pool_frames = 2;  // frames 5 and 15
  o.pool_recording_vehicle_only = true;
  o.z_channels = 16;
  o.checkpoint_every = 100000;
  const sim::SimConfig c;  // dataset.first_frame 5: the evaluation below walks 5, 15
  std::vector<double> losses;
  auto r = TrainPretrain(c, BevGrid(), o, [&](const TrainProgress& p) { losses.push_back(p.loss); });
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(losses.size(), static_cast<size_t>(o.steps));
  EXPECT_LT(losses.back(), 0.3 * losses[4]);
  EvalOptions e;
  e.weights = o.out_dir + "/model.pt";
  e.split = sim::Split::kTrain;
  e.snippets = 1;
  e.frame_stride = 10;
  e.max_frames_per_snippet = 2;
  e.z_channels = 16;
  auto ev = EvaluateNoFusion(c, BevGrid(), e);
  ASSERT_TRUE(ev.ok()) << ev.status();
  EXPECT_EQ(ev->frames, 2);
  std::printf("overfit: loss %.3f -> %.3f, AP@0.5 %.1f AP@0.7 %.1f on the 2 frames (>20 pts: %.1f)\n", losses[4], losses.back(),
              100 * ev->all.ap50.ap, 100 * ev->all.ap70.ap, 100 * ev->seen_20.ap50.ap);
  EXPECT_GE(100 * ev->all.ap50.ap, 90.0);
  fs::remove_all(o.out_dir);
}

TEST(TrainTest, CorruptOrMissingWeightsAreClearErrors) {
  EvalOptions o;
  o.weights = "/nonexistent/model.pt";
  o.snippets = 1;
  EXPECT_EQ(EvaluateNoFusion(sim::SimConfig(), BevGrid(), o).status().code(), StatusCode::kDataLoss);
  const fs::path d = TempDir("corrupt");
  fs::create_directories(d);
  std::ofstream(d / "model.pt") << "not a torch archive";
  o.weights = (d / "model.pt").string();
  const auto r = EvaluateNoFusion(sim::SimConfig(), BevGrid(), o);
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(r.status().message().find("cannot load weights"), std::string::npos);
  fs::remove_all(d);
}

// Weights record their grid: another cell size keeps every tensor shape, so without the
// record it would load and silently give wrong boxes.
TEST(TrainTest, WeightsUsedWithAnotherGridAreAClearError) {
  const std::string shipped = V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt";
  BevGrid other;
  other.cell_m = 0.4;
  ASSERT_EQ(other.Channels(), BevGrid().Channels());
  EvalOptions o;
  o.weights = shipped;
  o.snippets = 1;
  const auto r = EvaluateNoFusion(sim::SimConfig(), other, o);
  ASSERT_EQ(r.status().code(), StatusCode::kInvalidArgument) << r.status();
  EXPECT_NE(r.status().message().find("another BEV grid (0.5 m cells"), std::string::npos) << r.status();
  EXPECT_NE(r.status().message().find("(0.4 m cells"), std::string::npos) << r.status();
  // A file written on a grid records it: it loads there and nowhere else.
  auto net = LoadPnpNet(shipped, BevGrid());
  ASSERT_TRUE(net.ok()) << net.status();
  const fs::path d = TempDir("grid_record");
  fs::create_directories(d);
  const std::string saved = (d / "model.pt").string();
  ASSERT_TRUE(SavePnpNet(*net, other, saved).ok());
  EXPECT_TRUE(LoadPnpNet(saved, other).ok());
  EXPECT_EQ(LoadPnpNet(saved, BevGrid()).status().code(), StatusCode::kInvalidArgument);
  fs::remove_all(d);
}

// The shipped single-vehicle weights (the pretrained network, and its continuation that No
// Fusion and Output Fusion run) reproduce their manifests' regression numbers on a fixed
// test subset.
TEST(TrainTest, ShippedWeightsReproduceTheirManifest) {
  for (const char* name : {"pretrain", "pretrain_box"}) {
    SCOPED_TRACE(name);
    const fs::path dir = fs::path(V2V_SOURCE_DIR) / "deploy/models" / name;
    std::ifstream in(dir / "manifest.json");
    ASSERT_TRUE(in) << "no manifest at " << dir;
    const nlohmann::json m = nlohmann::json::parse(in);
    const auto& reg = m.at("regression_subset");
    EvalOptions o;
    o.weights = (dir / "model.pt").string();
    o.snippets = reg.at("snippets").get<int>();
    o.frame_stride = reg.at("frame_stride").get<int>();
    auto r = EvaluateNoFusion(sim::SimConfig(), BevGrid(), o);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_NEAR(100 * r->all.ap50.ap, reg.at("ap50").get<double>(), 1.0);
    EXPECT_NEAR(100 * r->all.ap70.ap, reg.at("ap70").get<double>(), 1.0);
  }
}


// The codec stage: resumable like pretrain, writes a model LoadLearnedCodec accepts, and the
// rate falls while fitting a few frames.
TEST(TrainTest, CodecStageResumesExactlyAndExportsALoadableCodec) {
  const std::string backbone = V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt";
  CodecTrainOptions o;
  o.backbone_weights = backbone;
  o.batch = 1;
  o.threads = 1;
  o.checkpoint_every = 1000;
  o.pool_snippets = 1;
  o.steps = 4;
  const sim::SimConfig c;
  const fs::path straight = TempDir("codec_straight"), split = TempDir("codec_split");
  o.out_dir = straight.string();
  ASSERT_TRUE(TrainCodec(c, BevGrid(), o).ok());
  o.out_dir = split.string();
  o.max_steps_this_run = 2;
  auto first = TrainCodec(c, BevGrid(), o);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_FALSE(first->finished);
  o.max_steps_this_run = 0;
  o.resume = true;
  auto second = TrainCodec(c, BevGrid(), o);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->steps_done, 4);
  auto a = compression::LoadLearnedCodec((straight / "model.pt").string());
  auto b = compression::LoadLearnedCodec((split / "model.pt").string());
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  compression::FeatureMap z{64, BevGrid().OutRows(), BevGrid().OutCols(), {}};
  z.data.assign(static_cast<size_t>(z.Elements()), 0.0f);
  for (size_t i = 0; i < z.data.size(); i += 37) z.data[i] = static_cast<float>(i % 7);
  // Same data, same noise, same optimiser state: the same weights, so the same bitstream.
  EXPECT_EQ(*(*a)->Encode(z), *(*b)->Encode(z));
  fs::remove_all(straight);
  fs::remove_all(split);
}

TEST(TrainTest, CodecRateFallsWhenFittingAFewFrames) {
  CodecTrainOptions o;
  o.backbone_weights = V2V_SOURCE_DIR "/deploy/models/pretrain/model.pt";
  o.out_dir = TempDir("codec_fit").string();
  o.steps = 40;
  o.batch = 2;
  o.pool_snippets = 1;
  o.checkpoint_every = 1000;
  std::vector<double> bytes;
  auto r = TrainCodec(sim::SimConfig(), BevGrid(), o, [&](const CodecTrainProgress& p) { bytes.push_back(p.bytes_per_message); });
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(bytes.size(), 40u);
  EXPECT_LT(bytes.back(), 0.8 * bytes.front());
  fs::remove_all(o.out_dir);
}

}  // namespace
}  // namespace v2v::perception
