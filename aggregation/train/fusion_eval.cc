#include "aggregation/train/fusion_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aggregation/fused_pnp.h"
#include "aggregation/output_fusion.h"
#include "aggregation/train/fusion_example.h"
#include "compression/feature_codec.h"
#include "compression/learned/learned_codec.h"
#include "perception/targets.h"
#include "sim/labels.h"
#include "sim/noise.h"
#include "sim/random.h"
#include "sim/sdv_selection.h"

namespace v2v::aggregation {
namespace {

using perception::EvalFrame;
using perception::GroundTruthObject;
using perception::ScoredDetection;
using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

int Bucket(int points) { return points == 0 ? 0 : points <= 6 ? 1 : points <= 20 ? 2 : 3; }
int SpeedBucket(double v) { return v < 1 ? 0 : v <= 10 ? 1 : 2; }

// Ground truth of the frame restricted by `in_set`; detections whose best match is an
// excluded box (the receiver itself, an SDV, or an object outside the set) are dropped
// rather than counted false.
EvalFrame ScoreFrame(const FusionExample& e, const std::vector<ScoredDetection>& dets, const std::function<bool(size_t)>& in_set) {
  std::vector<GroundTruthObject> scored;
  std::vector<RotatedBox> ignored{e.receiver_box};
  for (size_t k = 0; k < e.objects.size(); ++k) {
    if (e.is_sdv[k] || !in_set(k)) ignored.push_back(e.objects[k].box);
    else scored.push_back(e.objects[k]);
  }
  return perception::MakeEvalFrame(std::to_string(e.seed) + "/" + std::to_string(e.frame), std::move(scored), ignored, dets);
}

torch::Tensor BevTensor(const perception::BevGrid& g, const std::vector<float>& bev) {
  return torch::from_blob(const_cast<float*>(bev.data()), {1, g.Channels(), g.Rows(), g.Cols()});
}

// Detections as the vehicle whose footprint is `own` publishes them.
std::vector<ScoredDetection> Detect(const perception::BevGrid& g, perception::OutputNetwork& head, const torch::Tensor& z,
                                    const RotatedBox& own) {
  perception::DecodeOptions d;
  d.own_footprint = own;
  return perception::DetectOnZ(g, head, z, d);
}

OutputFusionOptions ReceiverOutputFusion(const RotatedBox& own) {
  OutputFusionOptions f;
  f.own_footprint = own;
  return f;
}

compression::FeatureMap ToMap(const torch::Tensor& z) {
  const torch::Tensor c = z.contiguous();
  return {static_cast<int>(c.size(1)), static_cast<int>(c.size(2)), static_cast<int>(c.size(3)),
          std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel())};
}

// What an Output Fusion message carries per detection: box (x, y, l, w, heading), score and
// 6 waypoints as float32 — 72 bytes — plus a 32-byte frame header (DetectionFrame in idl/).
constexpr double kDetectionBytes = 72, kDetectionHeaderBytes = 32;

}  // namespace

StatusOr<FusionEvalResult> EvaluateFusion(const sim::SimConfig& c, const perception::BevGrid& g, const FusionEvalOptions& o,
                                          const std::function<void(int, int)>& progress) {
  for (const std::string& m : o.methods)
    if (std::find_if(std::begin(kFusionMethods), std::end(kFusionMethods), [&](const char* k) { return m == k; }) ==
        std::end(kFusionMethods))
      return InvalidArgumentError("unknown method " + m + " (nofusion, output, lidar, v2vnet, v2vnet+codec, mixed)");
  auto wants = [&](const char* m) { return std::find(o.methods.begin(), o.methods.end(), m) != o.methods.end(); };
  if (o.snippets < 1 || o.frame_stride < 1) return InvalidArgumentError("snippets and frame stride must be >= 1");
  if (!(o.sdv_share >= 0 && o.sdv_share <= 1)) return InvalidArgumentError("SDV share must be in [0, 1]");
  if (!(o.delay_max_s >= 0 && o.delay_max_s <= 0.5)) return InvalidArgumentError("delay must be in [0, 0.5] s");
  if (!(o.pose_sigma_m >= 0) || !(o.heading_sigma_deg >= 0)) return InvalidArgumentError("noise levels must be >= 0");
  if (!(o.output_min_score >= 0 && o.output_min_score < 1)) return InvalidArgumentError("Output Fusion's send score must be in [0, 1)");
  at::set_num_threads(o.threads);
  V2V_ASSIGN_OR_RETURN(perception::PnpNet single, perception::LoadPnpNet(o.backbone_weights, g, o.z_channels));
  perception::PnpNet lidar_net = single;
  if (wants("lidar") && !o.lidar_weights.empty()) {
    V2V_ASSIGN_OR_RETURN(lidar_net, perception::LoadPnpNet(o.lidar_weights, g, o.z_channels));
  }
  FusedPnp fused{nullptr};
  if (wants("v2vnet") || wants("v2vnet+codec") || wants("mixed")) {
    V2V_ASSIGN_OR_RETURN(fused, LoadFusedPnp(o.fusion_weights, g));
    if (fused->v2vnet->config.z_channels != o.z_channels) return InvalidArgumentError("V2VNet model does not match z channels");
  }
  std::unique_ptr<compression::LearnedCodec> codec;
  if (wants("v2vnet+codec") || wants("mixed")) {
    V2V_ASSIGN_OR_RETURN(codec, compression::LoadLearnedCodec(o.codec_weights));
    if (codec->shape().z_channels != o.z_channels) return InvalidArgumentError("codec model does not match z channels");
  }
  const std::unique_ptr<compression::FeatureCodec> raw = compression::MakeRawCodec();
  torch::NoGradGuard no_grad;

  FusionEvalResult r;
  for (const std::string& m : o.methods) r.methods.push_back(MethodEval{m, {}, {}, 0, 0, 0, {}});
  std::vector<std::array<std::vector<EvalFrame>, 4>> bucket_frames(r.methods.size());
  std::vector<std::array<std::vector<EvalFrame>, 3>> speed_frames(r.methods.size());
  auto method = [&](const char* name) -> int {
    for (size_t i = 0; i < r.methods.size(); ++i)
      if (r.methods[i].method == name) return static_cast<int>(i);
    return -1;
  };
  const sim::SplitRange& range = sim::SplitSeeds(c.dataset, o.split);
  const int n = std::min(o.snippets, range.count);
  const int per = (c.NumFrames() - c.dataset.first_frame + o.frame_stride - 1) / o.frame_stride;
  int done = 0;
  for (int si = 0; si < n; ++si) {
    const sim::Scene scene = sim::GenerateScene(c, range.first_seed + static_cast<uint64_t>(si));
    const sim::RayCaster caster(scene);
    for (int frame = c.dataset.first_frame; frame < scene.NumFrames(); frame += o.frame_stride) {
      const uint64_t key = sim::HashSeed(o.seed, {scene.seed, static_cast<uint64_t>(frame)});
      sim::Rng rng(key);
      const std::vector<int> sdvs = sim::SelectSdvs(scene, frame, o.sdv_share, o.max_senders);
      const int receiver = scene.recording_actor;
      std::vector<int> senders;
      std::vector<double> delays;
      for (int s : sdvs)
        if (s != receiver) {
          senders.push_back(s);
          delays.push_back(rng.Uniform() * o.delay_max_s);
        }
      const FusionExample ex = BuildFusionExample(g, scene, caster, receiver, frame, senders, delays, o.threads);
      // What the receiver is told about each sender's pose.
      std::vector<Se2> told, T;
      for (const VehicleSweeps& s : ex.senders) {
        told.push_back(sim::NoisyPose(s.pose, {o.pose_sigma_m, o.heading_sigma_deg}, rng));
        T.push_back(RelativePose(ex.receiver.pose, told.back()));
      }
      // Each sender's own footprint: the detections it publishes leave itself out too.
      std::vector<RotatedBox> sender_box;
      for (const VehicleSweeps& s : ex.senders) sender_box.push_back(sim::OwnFootprint(scene, s.actor));
      r.mean_senders += static_cast<double>(senders.size());
      ++r.senders_histogram[std::min<size_t>(senders.size(), 7)];

      const std::vector<float> own_bev = VoxelizeOwn(g, ex.receiver);
      const torch::Tensor z_k = single->backbone->forward(BevTensor(g, own_bev)).contiguous();
      std::vector<torch::Tensor> z_i;
      std::vector<std::vector<float>> sender_bev;
      if (wants("output") || wants("v2vnet") || wants("v2vnet+codec") || wants("mixed"))
        for (const VehicleSweeps& s : ex.senders) {
          sender_bev.push_back(VoxelizeOwn(g, s));
          z_i.push_back(single->backbone->forward(BevTensor(g, sender_bev.back())).contiguous());
        }
      // V2VNet's z: its own backbone's after the joint stage, else the single-vehicle one's.
      torch::Tensor zf_k = z_k;
      std::vector<torch::Tensor> zf_i = z_i;
      if (fused && fused->backbone) {
        zf_k = fused->backbone->forward(BevTensor(g, own_bev)).contiguous();
        for (size_t i = 0; i < sender_bev.size(); ++i) zf_i[i] = fused->backbone->forward(BevTensor(g, sender_bev[i])).contiguous();
      }
      std::vector<std::pair<int, std::vector<ScoredDetection>>> results;
      std::vector<ScoredDetection> own_dets;
      if (wants("nofusion") || wants("output")) {
        const auto t0 = Clock::now();
        own_dets = Detect(g, single->head, z_k, ex.receiver_box);
        if (int m = method("nofusion"); m >= 0) {
          r.methods[static_cast<size_t>(m)].ms_receiver += Ms(t0, Clock::now());
          results.emplace_back(m, own_dets);
        }
      }
      if (int m = method("output"); m >= 0) {
        MethodEval& me = r.methods[static_cast<size_t>(m)];
        std::vector<SenderDetections> sd;
        for (size_t i = 0; i < z_i.size(); ++i) {
          sd.push_back({OutputMessage(Detect(g, single->head, z_i[i], sender_box[i]), o.output_min_score), T[i], ex.delay_s[i]});
          me.bytes_per_message += kDetectionHeaderBytes + kDetectionBytes * static_cast<double>(sd.back().detections.size());
          ++me.messages;
        }
        const auto t0 = Clock::now();
        std::vector<ScoredDetection> d = FuseOutputs(own_dets, sd, ReceiverOutputFusion(ex.receiver_box));
        me.ms_receiver += Ms(t0, Clock::now());
        results.emplace_back(m, std::move(d));
      }
      if (int m = method("lidar"); m >= 0) {
        MethodEval& me = r.methods[static_cast<size_t>(m)];
        std::vector<VehicleSweeps> coded(ex.senders.begin(), ex.senders.end());
        for (VehicleSweeps& s : coded) {
          V2V_ASSIGN_OR_RETURN(const size_t bytes, DracoRoundTrip(s, o.draco_bits));
          me.bytes_per_message += static_cast<double>(bytes);
          ++me.messages;
        }
        std::vector<const VehicleSweeps*> ptrs;
        for (const VehicleSweeps& s : coded) ptrs.push_back(&s);
        const auto t0 = Clock::now();
        const std::vector<float> merged = VoxelizeMerged(g, ex.receiver, ptrs, told);
        const torch::Tensor z = lidar_net->backbone->forward(BevTensor(g, merged));
        std::vector<ScoredDetection> d = Detect(g, lidar_net->head, z, ex.receiver_box);
        me.ms_receiver += Ms(t0, Clock::now());
        results.emplace_back(m, std::move(d));
      }
      for (const char* name : {"v2vnet", "v2vnet+codec"}) {
        const int m = method(name);
        if (m < 0) continue;
        MethodEval& me = r.methods[static_cast<size_t>(m)];
        const bool coded = std::string(name) == "v2vnet+codec";
        std::vector<SenderInput> in;
        for (size_t i = 0; i < zf_i.size(); ++i) {
          const compression::FeatureMap map = ToMap(zf_i[i]);
          const compression::FeatureCodec& cd = coded ? static_cast<const compression::FeatureCodec&>(*codec) : *raw;
          V2V_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, cd.Encode(map));
          V2V_ASSIGN_OR_RETURN(compression::FeatureMap back, cd.Decode(bytes.data(), bytes.size()));
          me.bytes_per_message += static_cast<double>(bytes.size());
          ++me.messages;
          in.push_back({torch::from_blob(back.data.data(), zf_i[i].sizes()).clone(), ex.delay_s[i], T[i]});
        }
        const auto t0 = Clock::now();
        AggregationStats st;
        const torch::Tensor z = fused->v2vnet->forward(zf_k, in, &st);
        std::vector<ScoredDetection> d = Detect(g, fused->head, z, ex.receiver_box);
        me.ms_receiver += Ms(t0, Clock::now());
        for (int k : st.rejected) r.rejected_senders += k;
        results.emplace_back(m, std::move(d));
      }
      if (int m = method("mixed"); m >= 0) {
        // Each sender sends sensor data, features or outputs with 1/3 chance each: LiDAR
        // senders' sweeps join the receiver's BEV, feature senders go through V2VNet on the
        // resulting z, output senders' detections are merged with the final ones.
        MethodEval& me = r.methods[static_cast<size_t>(m)];
        std::vector<const VehicleSweeps*> lidar_senders;
        std::vector<Se2> lidar_told;
        std::vector<SenderInput> feature_senders;
        std::vector<SenderDetections> output_senders;
        std::vector<VehicleSweeps> coded;
        coded.reserve(ex.senders.size());
        for (size_t i = 0; i < ex.senders.size(); ++i) {
          const int kind = static_cast<int>(sim::HashSeed(key, {0x313, static_cast<uint64_t>(ex.senders[i].actor)}) % 3);
          ++me.messages;
          if (kind == 0) {
            coded.push_back(ex.senders[i]);
            V2V_ASSIGN_OR_RETURN(const size_t bytes, DracoRoundTrip(coded.back(), o.draco_bits));
            me.bytes_per_message += static_cast<double>(bytes);
            lidar_senders.push_back(&coded.back());
            lidar_told.push_back(told[i]);
          } else if (kind == 1) {
            V2V_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, codec ? codec->Encode(ToMap(zf_i[i])) : raw->Encode(ToMap(zf_i[i])));
            V2V_ASSIGN_OR_RETURN(compression::FeatureMap back, codec ? codec->Decode(bytes.data(), bytes.size()) : raw->Decode(bytes.data(), bytes.size()));
            me.bytes_per_message += static_cast<double>(bytes.size());
            feature_senders.push_back({torch::from_blob(back.data.data(), zf_i[i].sizes()).clone(), ex.delay_s[i], T[i]});
          } else {
            output_senders.push_back({OutputMessage(Detect(g, single->head, z_i[i], sender_box[i]), o.output_min_score), T[i], ex.delay_s[i]});
            me.bytes_per_message += kDetectionHeaderBytes + kDetectionBytes * static_cast<double>(output_senders.back().detections.size());
          }
        }
        const auto t0 = Clock::now();
        const torch::Tensor z_mix =
            lidar_senders.empty()
                ? zf_k
                : V2VNetBackbone(fused, single)->forward(BevTensor(g, VoxelizeMerged(g, ex.receiver, lidar_senders, lidar_told))).contiguous();
        const torch::Tensor z = fused->v2vnet->forward(z_mix, feature_senders);
        std::vector<ScoredDetection> d =
            FuseOutputs(Detect(g, fused->head, z, ex.receiver_box), output_senders, ReceiverOutputFusion(ex.receiver_box));
        me.ms_receiver += Ms(t0, Clock::now());
        results.emplace_back(m, std::move(d));
      }
      for (auto& [m, dets] : results) {
        MethodEval& me = r.methods[static_cast<size_t>(m)];
        me.frames.push_back(ScoreFrame(ex, dets, [](size_t) { return true; }));
        for (int b = 0; b < 4; ++b)
          bucket_frames[static_cast<size_t>(m)][static_cast<size_t>(b)].push_back(
              ScoreFrame(ex, dets, [&](size_t k) { return Bucket(ex.points_ego[k]) == b; }));
        for (int b = 0; b < 3; ++b)
          speed_frames[static_cast<size_t>(m)][static_cast<size_t>(b)].push_back(
              ScoreFrame(ex, dets, [&](size_t k) { return SpeedBucket(ex.speed_mps[k]) == b; }));
      }
      ++r.frames;
      if (progress) progress(++done, n * per);
    }
  }
  if (r.frames > 0) r.mean_senders /= r.frames;
  for (size_t m = 0; m < r.methods.size(); ++m) {
    MethodEval& me = r.methods[m];
    me.all = perception::Evaluate(me.frames);
    for (int b = 0; b < 4; ++b) me.by_points[static_cast<size_t>(b)] = perception::Evaluate(bucket_frames[m][static_cast<size_t>(b)]);
    for (int b = 0; b < 3; ++b) me.by_speed[static_cast<size_t>(b)] = perception::Evaluate(speed_frames[m][static_cast<size_t>(b)]);
    if (me.messages > 0) me.bytes_per_message /= static_cast<double>(me.messages);
    if (r.frames > 0) me.ms_receiver /= r.frames;
  }
  if (o.bootstrap_resamples > 0) {
    std::vector<std::pair<std::string, const std::vector<EvalFrame>*>> frames;
    for (const MethodEval& me : r.methods) frames.emplace_back(me.method, &me.frames);
    std::vector<std::pair<std::string, std::string>> pairs;
    auto is_baseline = [](const std::string& m) {
      return std::find_if(std::begin(kFusionBaselines), std::end(kFusionBaselines), [&](const char* b) { return m == b; }) !=
             std::end(kFusionBaselines);
    };
    for (const MethodEval& a : r.methods)
      for (const MethodEval& b : r.methods)
        if (!is_baseline(a.method) && is_baseline(b.method)) pairs.emplace_back(a.method, b.method);
    perception::BootstrapOptions bo;
    bo.resamples = o.bootstrap_resamples;
    V2V_ASSIGN_OR_RETURN(r.paired_differences, perception::PairedBootstrap(frames, pairs, bo));
  }
  return r;
}

std::string FusionEvalToJson(const FusionEvalResult& r, const FusionEvalOptions& o) {
  nlohmann::json j;
  j["frames"] = r.frames;
  j["mean_senders"] = r.mean_senders;
  j["senders_histogram"] = r.senders_histogram;
  j["rejected_senders"] = r.rejected_senders;
  j["options"] = {{"split", sim::SplitName(o.split)}, {"snippets", o.snippets}, {"frame_stride", o.frame_stride},
                  {"sdv_share", o.sdv_share}, {"max_senders", o.max_senders}, {"delay_max_s", o.delay_max_s},
                  {"pose_sigma_m", o.pose_sigma_m}, {"heading_sigma_deg", o.heading_sigma_deg}, {"draco_bits", o.draco_bits}, {"output_min_score", o.output_min_score},
                  {"seed", o.seed}, {"backbone_weights", o.backbone_weights}, {"fusion_weights", o.fusion_weights}, {"lidar_weights", o.lidar_weights},
                  {"codec_weights", o.codec_weights}, {"threads", o.threads}};
  for (const MethodEval& me : r.methods) {
    nlohmann::json m;
    m["method"] = me.method;
    m["ap50"] = 100 * me.all.ap50.ap;
    m["ap70"] = 100 * me.all.ap70.ap;
    m["l2_1s"] = me.all.forecast.l2_1s;
    m["l2_2s"] = me.all.forecast.l2_2s;
    m["l2_3s"] = me.all.forecast.l2_3s;
    m["tcr_percent"] = me.all.forecast.tcr_percent;
    m["forecast_recall"] = me.all.forecast.recall;
    m["num_ground_truth"] = me.all.ap50.num_ground_truth;
    m["bytes_per_message"] = me.bytes_per_message;
    m["messages"] = me.messages;
    m["ms_receiver"] = me.ms_receiver;
    for (int b = 0; b < 4; ++b)
      m["by_points"][kPointBuckets[static_cast<size_t>(b)]] = {
          {"ap50", 100 * me.by_points[static_cast<size_t>(b)].ap50.ap}, {"ap70", 100 * me.by_points[static_cast<size_t>(b)].ap70.ap},
          {"objects", me.by_points[static_cast<size_t>(b)].ap50.num_ground_truth}};
    for (int b = 0; b < 3; ++b)
      m["by_speed"][kSpeedBuckets[static_cast<size_t>(b)]] = {
          {"ap50", 100 * me.by_speed[static_cast<size_t>(b)].ap50.ap}, {"ap70", 100 * me.by_speed[static_cast<size_t>(b)].ap70.ap},
          {"objects", me.by_speed[static_cast<size_t>(b)].ap50.num_ground_truth}};
    j["methods"].push_back(m);
  }
  j["paired_differences"] = nlohmann::json::array();
  for (const perception::PairedDifference& d : r.paired_differences)
    j["paired_differences"].push_back({{"method", d.method}, {"baseline", d.baseline}, {"metric", d.metric},
                                       {"observed", d.observed}, {"mean", d.mean}, {"ci95", {d.ci95_lo, d.ci95_hi}}});
  j["options"]["bootstrap_resamples"] = o.bootstrap_resamples;
  return j.dump(2);
}

std::string FusionEvalTable(const FusionEvalResult& r) {
  std::ostringstream s;
  s << "| method | AP@0.5 | AP@0.7 | l2 1 s | l2 2 s | l2 3 s | TCR | AP@0.5 0-pt | bytes/message |\n"
    << "|---|---|---|---|---|---|---|---|---|\n";
  char buf[256];
  for (const MethodEval& me : r.methods) {
    std::snprintf(buf, sizeof buf, "| %s | %.1f | %.1f | %.2f | %.2f | %.2f | %.1f | %.1f | %.0f |\n", me.method.c_str(),
                  100 * me.all.ap50.ap, 100 * me.all.ap70.ap, me.all.forecast.l2_1s, me.all.forecast.l2_2s,
                  me.all.forecast.l2_3s, me.all.forecast.tcr_percent, 100 * me.by_points[0].ap50.ap, me.bytes_per_message);
    s << buf;
  }
  return s.str();
}

std::string PairedDifferencesTable(const FusionEvalResult& r) {
  std::ostringstream s;
  s << "| method - baseline | AP@0.5 | AP@0.7 | l2 3 s (m) |\n|---|---|---|---|\n";
  // Three rows a pair, in kPairedMetrics' order (ap50, ap70, l2_3s).
  for (size_t i = 0; i + 3 <= r.paired_differences.size(); i += 3) {
    s << "| " << r.paired_differences[i].method << " - " << r.paired_differences[i].baseline << " |";
    for (size_t k = i; k < i + 3; ++k) {
      const perception::PairedDifference& x = r.paired_differences[k];
      char buf[96];
      const char* fmt = x.metric == "l2_3s" ? " %+.3f [%+.3f, %+.3f] |" : " %+.1f [%+.1f, %+.1f] |";
      std::snprintf(buf, sizeof buf, fmt, x.observed, x.ci95_lo, x.ci95_hi);
      s << buf;
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace v2v::aggregation
