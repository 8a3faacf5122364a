#include "perception/train/trainer.h"

#include <chrono>
#include <condition_variable>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "compression/feature_codec.h"
#include "compression/learned/learned_codec.h"
#include "perception/pnp_net.h"
#include "perception/train/batch_loader.h"
#include "perception/train/checkpoint.h"
#include "perception/train/sample_builder.h"
#include "perception/train/training_loop.h"
#include "sim/labels.h"
#include "sim/random.h"
#include "sim/scene.h"
#include "sim/sdv_selection.h"

namespace v2v::perception {
namespace {

namespace fs = std::filesystem;
NetConfig NetFor(const BevGrid& g, int z_channels) { return {g.Channels(), z_channels}; }

}  // namespace

StatusOr<TrainResult> TrainPretrain(const sim::SimConfig& c, const BevGrid& g, const TrainOptions& o,
                                    const std::function<void(const TrainProgress&)>& progress) {
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return IoError("cannot create " + o.out_dir + ": " + ec.message());
  at::set_num_threads(o.threads);
  torch::manual_seed(o.seed);
  PnpNet net{nullptr};
  if (o.init.empty()) {
    net = PnpNet(NetFor(g, o.z_channels));
  } else {
    V2V_ASSIGN_OR_RETURN(net, LoadPnpNet(o.init, g, o.z_channels));
  }
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.lr).weight_decay(1e-5));
  const TrainingLoopOptions lo = LoopOptionsOf(o, opt);
  int step = 0;
  const fs::path ckpt = fs::path(o.out_dir) / "checkpoint.pt";
  if (o.resume && fs::exists(ckpt)) {
    V2V_ASSIGN_OR_RETURN(step, LoadCheckpoint(*net, opt, ckpt.string()));
  }
  BatchLoader loader(c, g, o.seed, o.batch, static_cast<int64_t>(step) * o.batch,
                     SamplePool{o.pool_snippets, o.pool_frames, o.pool_recording_vehicle_only});
  net->train();
  double cls = 0, box = 0, forecast = 0;  // the last step's terms, read off the tensors once
  V2V_ASSIGN_OR_RETURN(
      const TrainingLoopResult loop,
      RunTrainingLoop(
          lo, opt, step,
          [&](int, double lr_scale) -> StatusOr<TrainingStep> {
            Batch b = loader.Next();
            const HeadOutput out = net->forward(b.bev);
            const LossTerms loss = PnpLoss(out, b.cls, b.box, b.fcst, o.box_beta);
            opt.zero_grad();
            loss.total.backward();
            torch::nn::utils::clip_grad_norm_(net->parameters(), 10.0);
            opt.step();
            cls = loss.cls.item<double>();
            box = loss.box.item<double>();
            forecast = loss.forecast.item<double>();
            return TrainingStep{loss.total.item<double>(), {{"cls", cls}, {"box", box}, {"forecast", forecast}, {"lr", o.lr * lr_scale}}};
          },
          [&](const TrainingTick& t) {
            if (progress)
              progress({t.step, t.total, t.loss_ema, cls, box, forecast, t.samples_per_s, t.elapsed_s});
          },
          [&](int at) { return SaveCheckpoint(*net, opt, at, ckpt.string()); }));
  V2V_RETURN_IF_ERROR(SaveCheckpoint(*net, opt, loop.steps_done, ckpt.string()));
  V2V_RETURN_IF_ERROR(SavePnpNet(net, g, (fs::path(o.out_dir) / "model.pt").string()));
  TrainResult r;
  r.steps_done = loop.steps_done;
  r.finished = loop.finished;
  r.final_loss = loop.loss_ema;
  r.seconds = loop.seconds;
  return r;
}

StatusOr<EvalResult> EvaluateNoFusion(const sim::SimConfig& c, const BevGrid& g, const EvalOptions& o,
                                      const std::function<void(int, int)>& progress) {
  at::set_num_threads(o.threads);
  V2V_ASSIGN_OR_RETURN(PnpNet net, LoadPnpNet(o.weights, g, o.z_channels));
  std::unique_ptr<compression::FeatureCodec> codec;
  if (o.codec == "raw") codec = compression::MakeRawCodec();
  else if (o.codec == "quantzstd") codec = compression::MakeQuantZstdCodec();
  else if (o.codec == "learned") {
    V2V_ASSIGN_OR_RETURN(std::unique_ptr<compression::LearnedCodec> learned, compression::LoadLearnedCodec(o.codec_weights));
    if (learned->shape().z_channels != o.z_channels) return InvalidArgumentError("codec model does not match the network's z channels");
    codec = std::move(learned);
  } else if (o.codec != "none") {
    return InvalidArgumentError("unknown codec " + o.codec);
  }
  torch::NoGradGuard no_grad;
  EvalResult r;
  std::vector<EvalFrame> seen;
  const sim::SplitRange& range = sim::SplitSeeds(c.dataset, o.split);
  const int n = std::min(o.snippets, range.count);
  int done = 0;
  int per = (c.NumFrames() - c.dataset.first_frame + o.frame_stride - 1) / o.frame_stride;
  if (o.max_frames_per_snippet > 0) per = std::min(per, o.max_frames_per_snippet);
  for (int i = 0; i < n; ++i) {
    const sim::Scene scene = sim::GenerateScene(c, range.first_seed + static_cast<uint64_t>(i));
    const sim::RayCaster caster(scene);
    for (int frame = c.dataset.first_frame, taken = 0;
         frame < scene.NumFrames() && (o.max_frames_per_snippet <= 0 || taken < o.max_frames_per_snippet);
         frame += o.frame_stride, ++taken) {
      const int ego = scene.recording_actor;
      const std::vector<int> sdvs = sim::SelectSdvs(scene, frame, 1.0);
      auto t0 = std::chrono::steady_clock::now();
      const BevSample s = BuildSample(g, scene, caster, ego, frame, o.threads);
      auto t1 = std::chrono::steady_clock::now();
      const torch::Tensor x = torch::from_blob(const_cast<float*>(s.bev.data()), {1, g.Channels(), g.Rows(), g.Cols()});
      torch::Tensor z = net->backbone->forward(x).contiguous();
      auto t2 = std::chrono::steady_clock::now();
      if (codec) {
        compression::FeatureMap m{static_cast<int>(z.size(1)), static_cast<int>(z.size(2)), static_cast<int>(z.size(3)),
                                  std::vector<float>(z.data_ptr<float>(), z.data_ptr<float>() + z.numel())};
        const auto c0 = std::chrono::steady_clock::now();
        V2V_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, codec->Encode(m));
        const auto c1 = std::chrono::steady_clock::now();
        V2V_ASSIGN_OR_RETURN(compression::FeatureMap back, codec->Decode(bytes.data(), bytes.size()));
        const auto c2 = std::chrono::steady_clock::now();
        r.bytes_per_message += static_cast<double>(bytes.size());
        r.ms_codec_encode += std::chrono::duration<double, std::milli>(c1 - c0).count();
        r.ms_codec_decode += std::chrono::duration<double, std::milli>(c2 - c1).count();
        z = torch::from_blob(back.data.data(), z.sizes()).clone();
        t2 = std::chrono::steady_clock::now();
      }
      const HeadOutput out = net->head->forward(z);
      const torch::Tensor score = torch::sigmoid(out.score_logits).contiguous();
      const torch::Tensor box = out.box.contiguous(), fc = out.forecast.contiguous();
      auto t3 = std::chrono::steady_clock::now();
      DecodeOptions decode;  // the ego drops detections on its own footprint, as every receiver
      decode.own_footprint = sim::OwnFootprint(scene, ego);
      std::vector<ScoredDetection> dets = Decode(g, score.data_ptr<float>(), box.data_ptr<float>(), fc.data_ptr<float>(), decode);
      auto t4 = std::chrono::steady_clock::now();
      // The voxelisation time excludes ray casting: time the voxeliser alone on this sample's sweeps.
      r.ms_backbone += std::chrono::duration<double, std::milli>(t2 - t1).count();
      r.ms_head += std::chrono::duration<double, std::milli>(t3 - t2).count();
      r.ms_decode += std::chrono::duration<double, std::milli>(t4 - t3).count();
      (void)t0;
      // Score: the ego itself and the other SDVs are ignored (neither true nor false positives).
      const std::string id = std::to_string(scene.seed) + "/" + std::to_string(frame);
      std::vector<GroundTruthObject> gt_all, gt_vis;
      std::vector<RotatedBox> ignored_all{*decode.own_footprint}, ignored_vis{*decode.own_footprint};
      for (size_t k = 0; k < s.objects.size(); ++k) {
        const bool is_sdv = std::find(sdvs.begin(), sdvs.end(), s.actor_ids[k]) != sdvs.end();
        if (is_sdv) {
          ignored_all.push_back(s.objects[k].box);
          ignored_vis.push_back(s.objects[k].box);
          continue;
        }
        gt_all.push_back(s.objects[k]);
        if (s.points[k] > 20) gt_vis.push_back(s.objects[k]);
        else ignored_vis.push_back(s.objects[k].box);
      }
      EvalFrame all = MakeEvalFrame(id, std::move(gt_all), ignored_all, dets);
      EvalFrame vis = MakeEvalFrame(id, std::move(gt_vis), ignored_vis, dets);
      r.frames_all.push_back(std::move(all));
      seen.push_back(std::move(vis));
      ++r.frames;
      if (progress) progress(++done, n * per);
    }
  }
  // Voxeliser timing on a representative sample (ray casting is the simulator's cost).
  {
    const sim::Scene scene = sim::GenerateScene(c, range.first_seed);
    const sim::RayCaster caster(scene);
    std::vector<std::vector<BevPoint>> pts(static_cast<size_t>(g.past_sweeps));
    std::vector<SweepView> views;
    for (int t = 0; t < g.past_sweeps; ++t) {
      const sim::LidarSweep sw = caster.CastFrame(scene.recording_actor, 100 - t, o.threads);
      for (const auto& p : sw.points) pts[static_cast<size_t>(t)].push_back({p.x, p.y, p.z, p.intensity});
      views.push_back({pts[static_cast<size_t>(t)].data(), pts[static_cast<size_t>(t)].size(), Se2()});
    }
    std::vector<float> buf(static_cast<size_t>(g.Channels()) * g.Rows() * g.Cols());
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 10; ++k) Voxelize(g, views, buf.data());
    r.ms_voxelize = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 10.0;
  }
  if (r.frames > 0) {
    r.ms_backbone /= r.frames;
    r.ms_head /= r.frames;
    r.ms_decode /= r.frames;
    r.bytes_per_message /= r.frames;
    r.ms_codec_encode /= r.frames;
    r.ms_codec_decode /= r.frames;
  }
  r.all = Evaluate(r.frames_all);
  r.seen_20 = Evaluate(seen);
  return r;
}

}  // namespace v2v::perception
