#include "vehicle/vehicle_bench.h"

#include <ATen/Parallel.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "aggregation/fusion_method.h"
#include "aggregation/method_settings.h"
#include "aggregation/train/fusion_example.h"
#include "core/setting_json.h"
#include "core/stats.h"
#include "core/inference_precision.h"
#include "runtime/pose6.h"
#include "sim/dataset.h"
#include "sim/labels.h"
#include "sim/lidar.h"
#include "sim/sdv_selection.h"

namespace v2v::vehicle {
namespace {

using aggregation::Method;
using aggregation::Stage;

double ProcessCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

StageQuantiles Summarise(const std::string& name, const std::vector<double>& ms) {
  StageQuantiles q;
  q.stage = name;
  q.p50 = Quantile(ms, 0.5);
  q.p95 = Quantile(ms, 0.95);
  for (double x : ms) q.mean += x / static_cast<double>(std::max<size_t>(1, ms.size()));
  return q;
}

// The frame of a snippet with the most senders in range, the first reaching `wanted`.
int BusiestFrame(const sim::Scene& scene, int first_frame, int wanted, std::vector<int>* senders) {
  int best = first_frame;
  senders->clear();
  for (int f = first_frame; f < scene.NumFrames(); f += 5) {
    std::vector<int> s;
    for (int v : sim::SelectSdvs(scene, f, 1.0, wanted))
      if (v != scene.recording_actor) s.push_back(v);
    if (s.size() > senders->size()) {
      *senders = s;
      best = f;
    }
    if (static_cast<int>(s.size()) >= wanted) break;
  }
  return best;
}

}  // namespace

StatusOr<VehicleBenchResult> BenchVehicle(const sim::SimConfig& c, const perception::BevGrid& g, const VehicleBenchOptions& o,
                                          const std::function<void(int, int)>& progress) {
  if (o.frames < 1 || o.reps < 1) return InvalidArgumentError("bench vehicle: frames and reps must be >= 1");
  if (o.senders < 0 || o.senders > 15) return InvalidArgumentError("bench vehicle: senders must be in [0, 15]");
  if (o.method == Method::kMixed) return InvalidArgumentError("bench vehicle: time one method, not mixed");
  VehicleBenchResult r;
  r.method = aggregation::MethodName(o.method);
  r.host = DescribeHostCpu();  // before pinning: the host's CPUs, not the one kept
  if (o.pin) {
    // Every thread started from here on (torch's, oneDNN's, OpenMP's) inherits this mask.
    const int cpu = sched_getcpu();
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu >= 0 ? cpu : 0, &set);
    r.pinned = sched_setaffinity(0, sizeof set, &set) == 0;
  }
  at::set_num_threads(1);
  V2V_ASSIGN_OR_RETURN(const std::shared_ptr<aggregation::MethodModels> models,
                       aggregation::MethodModels::Load(o, g, {o.method}));
  const sim::SplitRange& range = sim::SplitSeeds(c.dataset, sim::Split::kTest);
  const int n = std::min(o.frames, range.count);
  constexpr int kStages = static_cast<int>(Stage::kCount);
  // The chosen precision's sweeps and, where it is not fp32, the fp32 path's on the same
  // frames, alternating sweep by sweep (which goes first alternates too), so host drift and
  // cache state fall on both alike.
  struct Timings {
    std::vector<double> stage_ms[kStages], total_cpu, total_wall;
  };
  const Precision chosen = models->precision();
  V2V_ASSIGN_OR_RETURN(const Precision baseline, ResolvePrecision(o.baseline));
  if (baseline == Precision::kInt8) return InvalidArgumentError("--baseline must be fp32 or bf16");
  const bool compare = chosen != baseline;
  r.baseline = PrecisionName(baseline);
  Timings main_t, base_t;
  std::vector<double> sense;
  r.precision = PrecisionName(chosen);
  bool warmed = false;
  for (int si = 0; si < n; ++si) {
    const sim::Scene scene = sim::GenerateScene(c, range.first_seed + static_cast<uint64_t>(si));
    const sim::RayCaster caster(scene);
    const int64_t period_ns = scene.config.FramePeriodNs();
    std::vector<int> senders;
    const int busiest = BusiestFrame(scene, c.dataset.first_frame, o.senders, &senders);
    // The timed sweeps are consecutive frames from the busiest one, as a vehicle meets them:
    // every sweep has new poses, so new crops and new messages. (Repeating one frame let
    // oneDNN's primitive cache serve every crop shape after the first sweep — ~5 ms a sweep
    // more optimistic than a fleet.)
    const int first = std::max(c.dataset.first_frame, std::min(busiest, scene.NumFrames() - o.reps));
    // One frame's example and its senders' messages: their own vehicles' work, made before
    // the timed sweep.
    int frame = -1;
    aggregation::FusionExample ex;
    std::vector<runtime::AnyMessage> sent;
    std::vector<runtime::FusedFrame> in;
    auto prepare = [&](int f) -> Status {
      if (f == frame) return Status::Ok();
      frame = f;
      ex = aggregation::BuildFusionExample(g, scene, caster, scene.recording_actor, frame, senders,
                                           std::vector<double>(senders.size(), 0.0), 1);
      sent.assign(ex.senders.size(), runtime::AnyMessage());
      in.clear();
      for (size_t i = 0; i < ex.senders.size(); ++i) {
        const aggregation::VehicleSweeps& s = ex.senders[i];
        aggregation::Perception p(models, s, sim::OwnFootprint(scene, s.actor));
        V2V_ASSIGN_OR_RETURN(runtime::OutgoingMessage msg, p.Publish(aggregation::SendKind(o.method, scene.seed, s.actor, frame)));
        if (auto received = aggregation::AsReceived(std::move(msg), aggregation::NodeHeader(s, frame), ex.receiver.pose, &sent[i]))
          in.push_back(*received);
      }
      return Status::Ok();
    };
    // One timed sweep at precision p; false for the untimed warm-up of the run.
    auto timed_sweep = [&](Precision p, Timings* t, bool count) -> Status {
      models->SetPrecision(p);
      if (o.idle_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(o.idle_ms));
      // A receiver in steady state: it has heard its LiDAR senders' earlier sweeps.
      aggregation::StageTimes times;
      aggregation::Receiver rx(o.method, models, period_ns, &times);
      if (o.method == Method::kLidar)
        for (const aggregation::VehicleSweeps& s : ex.senders)
          V2V_RETURN_IF_ERROR(aggregation::RememberEarlierSweeps(rx, s, period_ns, o.draco_bits));
      const aggregation::StageTimes before = times;
      const double s0 = ProcessCpuMs();
      const sim::LidarSweep sweep = caster.Cast(scene.recording_actor, ex.receiver.start, 1);
      const double s1 = ProcessCpuMs();
      const auto w0 = std::chrono::steady_clock::now();
      aggregation::Perception own(models, ex.receiver, ex.receiver_box, &times);
      V2V_ASSIGN_OR_RETURN(runtime::OutgoingMessage mine,
                           own.Publish(aggregation::SendKind(o.method, scene.seed, scene.recording_actor, frame)));
      V2V_ASSIGN_OR_RETURN(const std::vector<perception::ScoredDetection> dets, rx.Fuse(own, in));
      const double c1 = ProcessCpuMs();
      const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count();
      if (!count) return Status::Ok();
      for (int k = 0; k < kStages; ++k)
        if (k != static_cast<int>(Stage::kSense)) t->stage_ms[k].push_back(times.ms[k] - before.ms[k]);
      t->total_cpu.push_back(c1 - s1);
      t->total_wall.push_back(wall);
      if (t == &main_t) {
        sense.push_back(s1 - s0);
        r.mean_message_bytes += aggregation::MessageBytes(mine);
        r.mean_senders += static_cast<double>(in.size());
        r.mean_points_per_sweep += static_cast<double>(sweep.points.size());
        r.mean_detections += static_cast<double>(dets.size());
        ++r.sweeps;
      }
      return Status::Ok();
    };
    for (int rep = warmed ? 0 : -1; rep < o.reps; ++rep) {
      // The first sweep of the run pays one-time costs (allocator, oneDNN primitives): untimed.
      const bool count = rep >= 0;
      // More sweeps than the snippet has frames after `first` repeat its last frame.
      V2V_RETURN_IF_ERROR(prepare(std::min(first + std::max(rep, 0), scene.NumFrames() - 1)));
      if (compare && rep % 2 == 0) V2V_RETURN_IF_ERROR(timed_sweep(baseline, &base_t, count));
      V2V_RETURN_IF_ERROR(timed_sweep(chosen, &main_t, count));
      if (compare && rep % 2 != 0) V2V_RETURN_IF_ERROR(timed_sweep(baseline, &base_t, count));
      warmed = true;
    }
    ++r.frames;
    if (progress) progress(si + 1, n);
  }
  for (double* x : {&r.mean_senders, &r.mean_message_bytes, &r.mean_points_per_sweep, &r.mean_detections}) *x /= std::max(1, r.sweeps);
  models->SetPrecision(chosen);
  for (int k = 0; k < kStages; ++k)
    if (k != static_cast<int>(Stage::kSense)) {
      r.stages.push_back(Summarise(aggregation::kStageNames[k], main_t.stage_ms[k]));
      if (compare) r.baseline_stages.push_back(Summarise(aggregation::kStageNames[k], base_t.stage_ms[k]));
    }
  r.total_cpu = Summarise("total", main_t.total_cpu);
  r.total_wall = Summarise("total_wall", main_t.total_wall);
  r.sense = Summarise("sense", sense);
  if (compare) r.baseline_total_cpu = Summarise("total", base_t.total_cpu);
  return r;
}

std::vector<Setting> VehicleBenchSettings(VehicleBenchOptions& o) {
  std::vector<Setting> s = {
      Setting("frames", "--frames", "test-split snippets, timed from the frame with the most senders", &o.frames)
          .Range(1, 1000),
      Setting("reps", "--reps", "timed sweeps per snippet: consecutive frames from its busiest, each with new poses and messages", &o.reps)
          .Range(1, 1000),
      Setting("senders", "--senders", "received messages to fuse per sweep (fewer where a frame has fewer SDVs in range)", &o.senders)
          .Range(0, 15),
      Setting("idle_ms", "--idle-ms", "sleep this long before each timed sweep, as a vehicle idles between its sweeps in a fleet",
              &o.idle_ms)
          .Range(0, 10000),
      Setting("pin", "!--no-pin", "do not bind the process to one CPU (threads may spread over the host)", &o.pin),
      Setting("baseline", "--baseline", "the precision timed beside --precision in the same run, sweep for sweep (the ratio's base)",
              &o.baseline)
          .OneOf({"fp32", "bf16"}),
  };
  return JoinSettings(std::move(s), aggregation::MethodSettings(o));
}

BenchReport ReportVehicleBench(const VehicleBenchResult& r, const VehicleBenchOptions& o) {
  auto quantiles = [](const StageQuantiles& q) { return nlohmann::json{{"p50", q.p50}, {"p95", q.p95}, {"mean", q.mean}}; };
  std::string t;
  char b[512];
  const bool compare = !r.baseline_stages.empty();
  std::snprintf(b, sizeof b, "%s vehicle on %s%s, dense convs at %s: %d snippets x %d consecutive sweeps, %.1f senders per sweep; thread CPU ms per sweep\n",
                r.method.c_str(), ToString(r.host).c_str(), r.pinned ? ", pinned to one CPU" : "", r.precision.c_str(), r.frames, o.reps,
                r.mean_senders);
  t += b;
  if (compare) {
    const char* base = r.baseline.c_str();
    std::snprintf(b, sizeof b, "(%s: the %s path on the same frames, timed in the same run, sweep for sweep)\n", base, base);
    t += b;
    std::snprintf(b, sizeof b, "| stage | p50 ms | p95 ms | mean ms | %s p50 ms | %s / this |\n|---|---|---|---|---|---|\n", base, base);
    t += b;
  } else {
    t += "| stage | p50 ms | p95 ms | mean ms |\n|---|---|---|---|\n";
  }
  nlohmann::json stages, baseline_stages;
  for (size_t i = 0; i < r.stages.size(); ++i) {
    const StageQuantiles& q = r.stages[i];
    std::snprintf(b, sizeof b, "| %s | %.2f | %.2f | %.2f |", q.stage.c_str(), q.p50, q.p95, q.mean);
    t += b;
    if (compare) {
      const StageQuantiles& f = r.baseline_stages[i];
      std::snprintf(b, sizeof b, " %.2f | %.2fx |", f.p50, f.p50 / std::max(q.p50, 1e-9));
      t += b;
      baseline_stages[f.stage] = quantiles(f);
    }
    t += "\n";
    stages[q.stage] = quantiles(q);
  }
  std::snprintf(b, sizeof b, "| **vehicle total (CPU)** | **%.1f** | **%.1f** | %.1f |", r.total_cpu.p50, r.total_cpu.p95, r.total_cpu.mean);
  t += b;
  if (compare) {
    std::snprintf(b, sizeof b, " **%.1f** | **%.2fx** |", r.baseline_total_cpu.p50, r.baseline_total_cpu.p50 / std::max(r.total_cpu.p50, 1e-9));
    t += b;
  }
  std::snprintf(b, sizeof b, "\n| vehicle total (wall) | %.1f | %.1f | %.1f |\n"
                "| sensing (V2V-Sim ray casting, the emulator's; apart) | %.1f | %.1f | %.1f |\n"
                "budget 50 ms per sweep on one core: %s (p50 %.1f ms = %.2fx the budget)\n",
                r.total_wall.p50, r.total_wall.p95, r.total_wall.mean, r.sense.p50,
                r.sense.p95, r.sense.mean, r.total_cpu.p50 <= 50 ? "held" : "NOT held", r.total_cpu.p50, r.total_cpu.p50 / 50.0);
  t += b;
  nlohmann::json j{
      {"method", r.method}, {"pinned_to_one_cpu", r.pinned}, {"torch_threads", 1}, {"frames", r.frames}, {"reps", o.reps},
      {"sweeps", r.sweeps}, {"mean_senders", r.mean_senders}, {"total_ms_p50", r.total_cpu.p50}, {"total_ms_p95", r.total_cpu.p95},
      {"total_ms_mean", r.total_cpu.mean}, {"total_wall_ms", quantiles(r.total_wall)}, {"stages", stages},
      {"sense_ms", quantiles(r.sense)}, {"budget_ms", 50}, {"mean_message_bytes", r.mean_message_bytes},
      {"mean_points_per_sweep", r.mean_points_per_sweep}, {"mean_detections", r.mean_detections}, {"precision", r.precision},
      {"weights", {{"backbone", o.backbone_weights}, {"fusion", o.fusion_weights}, {"codec", o.codec_weights}}}};
  if (compare)
    j[r.baseline + "_same_run"] = {{"total_ms_p50", r.baseline_total_cpu.p50},
                          {"total_ms_p95", r.baseline_total_cpu.p95},
                          {"total_ms_mean", r.baseline_total_cpu.mean},
                          {"stages", baseline_stages},
                          {"speedup_p50", r.baseline_total_cpu.p50 / std::max(r.total_cpu.p50, 1e-9)}};
  nlohmann::ordered_json out = j;
  VehicleBenchOptions settings_of = o;  // the settings bind mutable fields
  out["options"] = SettingsToJson(VehicleBenchSettings(settings_of));
  return {out.dump(1), t};
}

}  // namespace v2v::vehicle
