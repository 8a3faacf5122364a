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
  std::vector<double> stage_ms[kStages], total_cpu, total_wall, sense;
  bool warmed = false;
  for (int si = 0; si < n; ++si) {
    const sim::Scene scene = sim::GenerateScene(c, range.first_seed + static_cast<uint64_t>(si));
    const sim::RayCaster caster(scene);
    const int64_t period_ns = scene.config.FramePeriodNs();
    std::vector<int> senders;
    const int frame = BusiestFrame(scene, c.dataset.first_frame, o.senders, &senders);
    const aggregation::FusionExample ex = aggregation::BuildFusionExample(
        g, scene, caster, scene.recording_actor, frame, senders, std::vector<double>(senders.size(), 0.0), 1);
    r.mean_senders += static_cast<double>(senders.size());
    // The senders' messages: their own vehicles' work, made before the timed sweep.
    std::vector<runtime::AnyMessage> sent(ex.senders.size());
    std::vector<runtime::FusedFrame> in;
    for (size_t i = 0; i < ex.senders.size(); ++i) {
      const aggregation::VehicleSweeps& s = ex.senders[i];
      aggregation::Perception p(models, s, sim::OwnFootprint(scene, s.actor));
      V2V_ASSIGN_OR_RETURN(runtime::OutgoingMessage msg, p.Publish(aggregation::SendKind(o.method, scene.seed, s.actor, frame)));
      runtime::FrameHeader h;
      h.sender_id = static_cast<uint32_t>(s.actor);
      h.seq = static_cast<uint64_t>(frame);
      h.sweep_start_ns = s.start.ns();
      h.pose = runtime::ToPose6(s.pose);
      if (!aggregation::ToAnyMessage(std::move(msg), h, &sent[i])) continue;
      in.push_back({h.sender_id, 0, h.pose, runtime::RelativePose6(ex.receiver.pose, h.pose), &sent[i]});
    }
    for (int rep = warmed ? 0 : -1; rep < o.reps; ++rep) {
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
      if (rep < 0) {
        warmed = true;  // the first sweep of the run pays one-time costs (allocator, oneDNN primitives)
        continue;
      }
      for (int k = 0; k < kStages; ++k)
        if (k != static_cast<int>(Stage::kSense)) stage_ms[k].push_back(times.ms[k] - before.ms[k]);
      sense.push_back(s1 - s0);
      total_cpu.push_back(c1 - s1);
      total_wall.push_back(wall);
      r.mean_message_bytes += aggregation::MessageBytes(mine);
      r.mean_points_per_sweep += static_cast<double>(sweep.points.size());
      r.mean_detections += static_cast<double>(dets.size());
      ++r.sweeps;
    }
    ++r.frames;
    if (progress) progress(si + 1, n);
  }
  r.mean_senders /= std::max(1, r.frames);
  for (double* x : {&r.mean_message_bytes, &r.mean_points_per_sweep, &r.mean_detections}) *x /= std::max(1, r.sweeps);
  for (int k = 0; k < kStages; ++k)
    if (k != static_cast<int>(Stage::kSense)) r.stages.push_back(Summarise(aggregation::kStageNames[k], stage_ms[k]));
  r.total_cpu = Summarise("total", total_cpu);
  r.total_wall = Summarise("total_wall", total_wall);
  r.sense = Summarise("sense", sense);
  return r;
}

std::vector<Setting> VehicleBenchSettings(VehicleBenchOptions& o) {
  std::vector<Setting> s = {
      Setting("frames", "--frames", "test-split frames, one per snippet (the snippet's frame with the most senders)", &o.frames)
          .Range(1, 1000),
      Setting("reps", "--reps", "timed sweeps per frame", &o.reps).Range(1, 1000),
      Setting("senders", "--senders", "received messages to fuse per sweep (fewer where a frame has fewer SDVs in range)", &o.senders)
          .Range(0, 15),
      Setting("idle_ms", "--idle-ms", "sleep this long before each timed sweep, as a vehicle idles between its sweeps in a fleet",
              &o.idle_ms)
          .Range(0, 10000),
      Setting("pin", "!--no-pin", "do not bind the process to one CPU (threads may spread over the host)", &o.pin),
  };
  return JoinSettings(std::move(s), aggregation::MethodSettings(o));
}

BenchReport ReportVehicleBench(const VehicleBenchResult& r, const VehicleBenchOptions& o) {
  auto quantiles = [](const StageQuantiles& q) { return nlohmann::json{{"p50", q.p50}, {"p95", q.p95}, {"mean", q.mean}}; };
  std::string t;
  char b[512];
  std::snprintf(b, sizeof b, "%s vehicle on %s%s: %d frames x %d sweeps, %.1f senders fused per sweep; thread CPU ms per sweep\n",
                r.method.c_str(), ToString(r.host).c_str(), r.pinned ? ", pinned to one CPU" : "", r.frames, o.reps, r.mean_senders);
  t += b;
  t += "| stage | p50 ms | p95 ms | mean ms |\n|---|---|---|---|\n";
  nlohmann::json stages;
  for (const StageQuantiles& q : r.stages) {
    std::snprintf(b, sizeof b, "| %s | %.2f | %.2f | %.2f |\n", q.stage.c_str(), q.p50, q.p95, q.mean);
    t += b;
    stages[q.stage] = quantiles(q);
  }
  std::snprintf(b, sizeof b, "| **vehicle total (CPU)** | **%.1f** | **%.1f** | %.1f |\n| vehicle total (wall) | %.1f | %.1f | %.1f |\n"
                "| sensing (V2V-Sim ray casting, the emulator's; apart) | %.1f | %.1f | %.1f |\n"
                "budget 50 ms per sweep on one core: %s (p50 %.1f ms = %.2fx the budget)\n",
                r.total_cpu.p50, r.total_cpu.p95, r.total_cpu.mean, r.total_wall.p50, r.total_wall.p95, r.total_wall.mean, r.sense.p50,
                r.sense.p95, r.sense.mean, r.total_cpu.p50 <= 50 ? "held" : "NOT held", r.total_cpu.p50, r.total_cpu.p50 / 50.0);
  t += b;
  const nlohmann::json j{
      {"method", r.method}, {"pinned_to_one_cpu", r.pinned}, {"torch_threads", 1}, {"frames", r.frames}, {"reps", o.reps},
      {"sweeps", r.sweeps}, {"mean_senders", r.mean_senders}, {"total_ms_p50", r.total_cpu.p50}, {"total_ms_p95", r.total_cpu.p95},
      {"total_ms_mean", r.total_cpu.mean}, {"total_wall_ms", quantiles(r.total_wall)}, {"stages", stages},
      {"sense_ms", quantiles(r.sense)}, {"budget_ms", 50}, {"mean_message_bytes", r.mean_message_bytes},
      {"mean_points_per_sweep", r.mean_points_per_sweep}, {"mean_detections", r.mean_detections},
      {"weights", {{"backbone", o.backbone_weights}, {"fusion", o.fusion_weights}, {"codec", o.codec_weights}}}};
  nlohmann::ordered_json out = j;
  VehicleBenchOptions settings_of = o;  // the settings bind mutable fields
  out["options"] = SettingsToJson(VehicleBenchSettings(settings_of));
  return {out.dump(1), t};
}

}  // namespace v2v::vehicle
