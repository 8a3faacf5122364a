#include "aggregation/train/fusion_eval.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aggregation/fusion_method.h"
#include "aggregation/train/eval_settings.h"
#include "aggregation/train/fusion_example.h"
#include "compression/codec_bench.h"
#include "perception/int8_head.h"
#include "core/model_paths.h"
#include "core/stats.h"
#include "core/setting_json.h"
#include "runtime/pose6.h"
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
int SpeedBucket(double v) { return v < kMovingMps ? 0 : v <= 10 ? 1 : 2; }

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

}  // namespace

StatusOr<FusionEvalResult> EvaluateFusion(const sim::SimConfig& c, const perception::BevGrid& g, const FusionEvalOptions& o,
                                          const std::function<void(int, int)>& progress) {
  if (o.snippets < 1 || o.frame_stride < 1) return InvalidArgumentError("snippets and frame stride must be >= 1");
  if (!(o.sdv_share >= 0 && o.sdv_share <= 1)) return InvalidArgumentError("SDV share must be in [0, 1]");
  if (!(o.delay_max_s >= 0 && o.delay_max_s <= 0.5)) return InvalidArgumentError("delay must be in [0, 0.5] s");
  if (!(o.pose_sigma_m >= 0) || !(o.heading_sigma_deg >= 0)) return InvalidArgumentError("noise levels must be >= 0");
  std::vector<Method> methods;
  for (const std::string& m : o.methods) {
    V2V_ASSIGN_OR_RETURN(const Method x, ParseMethod(m));
    methods.push_back(x);
  }
  at::set_num_threads(o.threads);
  if (!o.calibrate_int8.empty() && (methods.size() != 1 || o.precision != "fp32"))
    return InvalidArgumentError("--calibrate-int8 measures one method's output network: one --method, --precision fp32");
  V2V_ASSIGN_OR_RETURN(const std::shared_ptr<MethodModels> models, MethodModels::Load(o, g, methods));
  std::shared_ptr<perception::Int8Observer> observer;
  if (!o.calibrate_int8.empty()) {
    observer = std::make_shared<perception::Int8Observer>();
    models->ObserveHeads(observer, methods[0]);
  }

  FusionEvalResult r;
  r.v2vnet_graph = models->V2VNetGraph();
  for (const std::string& m : o.methods) {
    r.methods.emplace_back();
    r.methods.back().method = m;
  }
  std::vector<std::array<std::vector<EvalFrame>, 4>> bucket_frames(r.methods.size());
  std::vector<std::array<std::vector<EvalFrame>, 3>> speed_frames(r.methods.size());
  const sim::SplitRange& range = sim::SplitSeeds(c.dataset, o.split);
  const int n = std::min(o.snippets, range.count);
  const int per = (c.NumFrames() - c.dataset.first_frame + o.frame_stride - 1) / o.frame_stride;
  int done = 0;
  for (int si = 0; si < n; ++si) {
    const sim::Scene scene = sim::GenerateScene(c, range.first_seed + static_cast<uint64_t>(si));
    const sim::RayCaster caster(scene);
    const int64_t period_ns = scene.config.FramePeriodNs();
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
      // What the receiver is told about each sender's pose, and each vehicle's perception
      // (its footprint: what it publishes leaves itself out).
      std::vector<runtime::Pose6> told;
      for (const VehicleSweeps& s : ex.senders)
        told.push_back(runtime::ToPose6(sim::NoisyPose(s.pose, {o.pose_sigma_m, o.heading_sigma_deg}, rng)));
      Perception own(models, ex.receiver, ex.receiver_box);
      std::vector<Perception> sender;
      for (const VehicleSweeps& s : ex.senders) sender.emplace_back(models, s, sim::OwnFootprint(scene, s.actor));
      r.mean_senders += static_cast<double>(senders.size());
      ++r.senders_histogram[std::min<size_t>(senders.size(), 7)];

      std::vector<std::pair<int, std::vector<ScoredDetection>>> results;
      for (size_t mi = 0; mi < methods.size(); ++mi) {
        MethodEval& me = r.methods[mi];
        // A fresh receiver: frames are scored in isolation.
        Receiver rx(methods[mi], models, period_ns);
        std::vector<runtime::AnyMessage> sent(ex.senders.size());
        std::vector<runtime::FusedFrame> in;
        for (size_t i = 0; i < ex.senders.size(); ++i) {
          const VehicleSweeps& s = ex.senders[i];
          const Method kind = SendKind(methods[mi], scene.seed, s.actor, frame);
          V2V_ASSIGN_OR_RETURN(runtime::OutgoingMessage msg, sender[i].Publish(kind));
          me.message_bytes.push_back(MessageBytes(msg));
          // Stamped with its odometry; the receiver localises it by `told`.
          std::optional<runtime::FusedFrame> f =
              AsReceived(std::move(msg), NodeHeader(s, frame), ex.receiver.pose, &sent[i], std::llround(ex.delay_s[i] * 1e9), told[i]);
          if (!f) continue;
          ++me.messages;
          if (kind == Method::kLidar) V2V_RETURN_IF_ERROR(RememberEarlierSweeps(rx, s, period_ns, o.draco_bits));
          in.push_back(*f);
        }
        own.Prepare(methods[mi]);
        const auto t0 = Clock::now();
        V2V_ASSIGN_OR_RETURN(std::vector<ScoredDetection> d, rx.Fuse(own, in));
        me.ms_receiver += Ms(t0, Clock::now());
        for (const auto& [why, count] : rx.rejections())
          if (why.rfind("v2vnet_", 0) == 0) r.rejected_senders += static_cast<int>(count);
        results.emplace_back(static_cast<int>(mi), std::move(d));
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
        me.moving_frames.push_back(ScoreFrame(ex, dets, [&](size_t k) { return ex.speed_mps[k] >= kMovingMps; }));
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
    me.moving = perception::Evaluate(me.moving_frames);
    if (!me.message_bytes.empty()) {
      for (double b : me.message_bytes) me.bytes_per_message += b / static_cast<double>(me.message_bytes.size());
      me.bytes_p99 = Quantile(me.message_bytes, 0.99);
      size_t fit = 0;
      for (double b : me.message_bytes) fit += b <= static_cast<double>(compression::kOnePacketBytes);
      me.one_packet_share = static_cast<double>(fit) / static_cast<double>(me.message_bytes.size());
    }
    if (r.frames > 0) me.ms_receiver /= r.frames;
  }
  if (o.bootstrap_resamples > 0) {
    std::vector<std::pair<std::string, const std::vector<EvalFrame>*>> frames, moving;
    for (const MethodEval& me : r.methods) {
      frames.emplace_back(me.method, &me.frames);
      moving.emplace_back(me.method, &me.moving_frames);
    }
    std::vector<std::pair<std::string, std::string>> pairs;
    auto is_baseline = [](const std::string& m) {
      const StatusOr<Method> x = ParseMethod(m);
      return x.ok() && Info(*x).baseline;
    };
    for (const MethodEval& a : r.methods)
      for (const MethodEval& b : r.methods)
        if (!is_baseline(a.method) && is_baseline(b.method)) pairs.emplace_back(a.method, b.method);
    // What compression costs: each coded form of V2VNet against V2VNet on raw z, same frames.
    auto is_coded_v2vnet = [](const std::string& m) {
      const StatusOr<Method> x = ParseMethod(m);
      return x.ok() && (*x == Method::kV2VNetCodec || *x == Method::kV2VNetQuant8);
    };
    for (const MethodEval& a : r.methods)
      for (const MethodEval& b : r.methods)
        if (is_coded_v2vnet(a.method) && b.method == MethodName(Method::kV2VNet)) pairs.emplace_back(a.method, b.method);
    perception::BootstrapOptions bo;
    bo.resamples = o.bootstrap_resamples;
    V2V_ASSIGN_OR_RETURN(r.paired_differences, perception::PairedBootstrap(frames, pairs, bo));
    V2V_ASSIGN_OR_RETURN(r.paired_differences_moving, perception::PairedBootstrap(moving, pairs, bo));
  }
  if (observer) {
    models->ObserveHeads(nullptr, methods[0]);
    perception::Int8Calibration cal = observer->Ranges();
    if (cal.blocks.empty()) return FailedPreconditionError("--calibrate-int8: the output network never ran on these frames");
    cal.weights = models->HeadWeights(methods[0]);
    V2V_ASSIGN_OR_RETURN(cal.weights_crc32c, perception::FileCrc32c(ResolveModelPath(cal.weights)));
    cal.measured_with = "v2v eval --method " + o.methods[0] + " --split " + sim::SplitName(o.split) + " --snippets " +
                        std::to_string(o.snippets) + " --frame-stride " + std::to_string(o.frame_stride) +
                        (o.codec_budget_bytes > 0 ? " --codec-budget " + std::to_string(o.codec_budget_bytes) : "") +
                        " --calibrate-int8 " + o.calibrate_int8;
    V2V_RETURN_IF_ERROR(perception::SaveInt8Calibration(cal, o.calibrate_int8));
  }
  return r;
}

std::string FusionEvalToJson(const FusionEvalResult& r, const FusionEvalOptions& o) {
  nlohmann::json j;
  j["frames"] = r.frames;
  j["mean_senders"] = r.mean_senders;
  j["senders_histogram"] = r.senders_histogram;
  j["rejected_senders"] = r.rejected_senders;
  if (!r.v2vnet_graph.empty()) j["v2vnet_graph"] = r.v2vnet_graph;
  FusionEvalOptions settings_of = o;  // the settings bind mutable fields
  j["options"] = SettingsToJson(FusionEvalSettings(settings_of));
  j["options"]["split"] = sim::SplitName(o.split);
  for (const MethodEval& me : r.methods) {
    nlohmann::json m = nlohmann::json::parse(perception::MetricsToJson(me.all, false));
    m["method"] = me.method;
    m["bytes_per_message"] = me.bytes_per_message;
    m["bytes_p99"] = me.bytes_p99;
    m["one_packet_share"] = me.one_packet_share;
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
    m["moving"] = {{"min_speed_mps", kMovingMps}, {"ap50", 100 * me.moving.ap50.ap}, {"ap70", 100 * me.moving.ap70.ap},
                   {"objects", me.moving.ap50.num_ground_truth}};
    j["methods"].push_back(m);
  }
  auto differences = [](const std::vector<perception::PairedDifference>& ds) {
    nlohmann::json a = nlohmann::json::array();
    for (const perception::PairedDifference& d : ds)
      a.push_back({{"method", d.method}, {"baseline", d.baseline}, {"metric", d.metric},
                   {"observed", d.observed}, {"mean", d.mean}, {"ci95", {d.ci95_lo, d.ci95_hi}}});
    return a;
  };
  j["paired_differences"] = differences(r.paired_differences);
  j["paired_differences_moving"] = differences(r.paired_differences_moving);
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
  if (!r.methods.empty())  // the same frames, hence objects, for every method
    s << "\n" << r.methods[0].all.ap50.num_ground_truth << " objects scored in " << r.frames << " frames ("
      << r.methods[0].moving.ap50.num_ground_truth << " of them moving).\n";
  bool v2vnet = false;
  for (const MethodEval& me : r.methods) v2vnet |= me.method.rfind("v2vnet", 0) == 0 || me.method == "mixed";
  if (v2vnet && !r.v2vnet_graph.empty()) s << "\nV2VNet rows: the graph of the evaluated model is a " << r.v2vnet_graph << ".\n";
  return s.str();
}

std::string PairedDifferencesTable(const FusionEvalResult& r, bool moving) {
  const std::vector<perception::PairedDifference>& d = moving ? r.paired_differences_moving : r.paired_differences;
  std::ostringstream s;
  s << "| method - baseline | AP@0.5 | AP@0.7 | l2 3 s (m) |\n|---|---|---|---|\n";
  // Three rows a pair, in kPairedMetrics' order (ap50, ap70, l2_3s).
  for (size_t i = 0; i + 3 <= d.size(); i += 3) {
    s << "| " << d[i].method << " - " << d[i].baseline << " |";
    for (size_t k = i; k < i + 3; ++k) {
      const perception::PairedDifference& x = d[k];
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
