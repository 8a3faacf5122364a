#include "vehicle/vehicle_pipeline.h"

#include <ATen/Parallel.h>

#include <cstdio>
#include <map>
#include <optional>

#include "aggregation/fusion_method.h"
#include "runtime/pose6.h"

namespace v2v::vehicle {
namespace {

using aggregation::Method;
using aggregation::Stage;
using aggregation::VehicleSweeps;

}  // namespace

struct VehiclePipeline::Impl {
  PipelineOptions o;
  runtime::SensorSource* sensor = nullptr;
  perception::BevGrid grid;
  int actor = 0;
  RotatedBox footprint;  // this vehicle's box in its own frame
  int64_t period_ns = 0;
  std::shared_ptr<aggregation::MethodModels> models;
  std::optional<aggregation::Receiver> receiver;
  aggregation::StageTimes times;

  // Own sweeps by start time (the past ones are reused, not recast).
  std::map<int64_t, std::pair<std::vector<perception::BevPoint>, Se2>> own_sweeps;
  // Each sweep's perception from its Produce to its Fuse. With a fusion window longer than
  // the sweep period the next sweep's Produce comes before this one's deadline, so more than
  // one is in flight; each is computed once.
  std::map<int, aggregation::Perception> in_flight;

  // The sweeps start, start - period, ... of this vehicle (in emulation the same ray caster
  // calls as aggregation::CastVehicle, so the same points). One the sensor no longer has
  // (a live source at start-up) is empty, at the current pose.
  StatusOr<VehicleSweeps> Sense(int64_t start_ns) {
    aggregation::StageTimer t(&times, Stage::kSense);
    VehicleSweeps v;
    v.actor = actor;
    v.start = SimTime::FromNanoseconds(start_ns);
    for (int k = 0; k < grid.past_sweeps; ++k) {
      const int64_t s = start_ns - period_ns * k;
      auto it = own_sweeps.find(s);
      if (it == own_sweeps.end()) {
        StatusOr<runtime::SensorSweep> sw = sensor->Sweep(s);
        if (!sw.ok() && (k == 0 || sw.status().code() != StatusCode::kNotFound)) return sw.status();
        std::vector<perception::BevPoint> pts;
        if (sw.ok()) {
          pts.reserve(sw->points.size());
          for (const runtime::SensorPoint& p : sw->points) pts.push_back({p.x, p.y, p.z, p.intensity});
        }
        it = own_sweeps.emplace(s, std::make_pair(std::move(pts), sw.ok() ? sw->pose : sensor->EgoPose(s))).first;
      }
      v.sweeps.push_back(it->second.first);
      v.sweep_poses.push_back(it->second.second);
    }
    v.pose = v.sweep_poses[0];
    own_sweeps.erase(own_sweeps.begin(), own_sweeps.lower_bound(start_ns - period_ns * (grid.past_sweeps - 1)));
    return v;
  }

  StatusOr<aggregation::Perception*> Perceive(int frame, int64_t start_ns) {
    auto it = in_flight.find(frame);
    if (it == in_flight.end()) {
      // A sweep whose deadline never came (a node stopped mid-run) is not kept forever.
      in_flight.erase(in_flight.begin(), in_flight.lower_bound(frame - kMaxInFlight));
      V2V_ASSIGN_OR_RETURN(VehicleSweeps sweeps, Sense(start_ns));
      it = in_flight.emplace(frame, aggregation::Perception(models, std::move(sweeps), footprint, &times)).first;
    }
    return &it->second;
  }
  static constexpr int kMaxInFlight = 8;

  // One untimed sweep before the run on a synthetic scene — this vehicle's sweeps empty, one
  // sender 30 m ahead sending what this vehicle sends — through a receiver of its own that is
  // then dropped, so no counter of the run moves. It pays the one-time costs (oneDNN's
  // primitives for the full-map shapes, the bf16 weights, the allocator's arenas), which
  // otherwise land on the first sweeps of every vehicle at once: in the main job the first
  // three sweeps of all five vehicles missed their deadlines by 20-80 ms (sim).
  Status WarmUp() {
    VehicleSweeps own;
    own.actor = actor;
    own.sweeps.assign(static_cast<size_t>(grid.past_sweeps), {});
    own.sweep_poses.assign(static_cast<size_t>(grid.past_sweeps), Se2());
    VehicleSweeps other = own;
    other.actor = actor + 1;
    other.pose = Se2(30.0, 0.0, 0.0);
    other.sweep_poses.assign(static_cast<size_t>(grid.past_sweeps), other.pose);
    const aggregation::Method kind = aggregation::SendKind(o.method, o.send_seed, actor, 0);
    aggregation::Perception sender(models, other, footprint);
    V2V_ASSIGN_OR_RETURN(runtime::OutgoingMessage msg, sender.Publish(kind));
    runtime::AnyMessage any;
    std::vector<runtime::FusedFrame> in;
    if (auto f = aggregation::AsReceived(std::move(msg), aggregation::NodeHeader(other, 0), own.pose, &any)) in.push_back(*f);
    aggregation::Perception self(models, own, footprint);
    V2V_RETURN_IF_ERROR(self.Publish(kind).status());
    aggregation::Receiver rx(o.method, models, period_ns);
    return rx.Fuse(self, in).status();
  }
};

StatusOr<std::unique_ptr<VehiclePipeline>> VehiclePipeline::Create(const PipelineOptions& o, runtime::SensorSource& sensor,
                                                                   const perception::BevGrid& grid, int actor) {
  if (actor < 0) return InvalidArgumentError("pipeline: vehicle id " + std::to_string(actor) + " is negative");
  if (sensor.SweepPeriodNs() <= 0) return InvalidArgumentError("pipeline: the sensor's sweep period must be > 0");
  if (o.threads < 1) return InvalidArgumentError("pipeline: threads must be >= 1");
  std::unique_ptr<VehiclePipeline> p(new VehiclePipeline());
  auto m = std::make_unique<Impl>();
  m->o = o;
  m->sensor = &sensor;
  m->grid = grid;
  m->actor = actor;
  m->footprint = sensor.EgoFootprint();
  m->period_ns = sensor.SweepPeriodNs();
  at::set_num_threads(o.threads);
  auto models = aggregation::MethodModels::Load(o, grid, {o.method});
  if (!models.ok()) return Status(models.status().code(), "pipeline: " + models.status().message());
  m->models = std::move(*models);
  m->receiver.emplace(o.method, m->models, m->period_ns, &m->times);
  // Not fatal: the run would only pay the one-time costs on its first sweeps instead.
  if (const Status w = m->WarmUp(); !w.ok()) std::fprintf(stderr, "pipeline: warm-up sweep failed (%s)\n", w.ToString().c_str());
  p->impl_ = std::move(m);
  return p;
}

VehiclePipeline::~VehiclePipeline() = default;

StatusOr<runtime::OutgoingMessage> VehiclePipeline::Produce(int frame, int64_t start) {
  Impl& m = *impl_;
  V2V_ASSIGN_OR_RETURN(aggregation::Perception* p, m.Perceive(frame, start));
  return p->Publish(aggregation::SendKind(m.o.method, m.o.send_seed, m.actor, frame));
}

StatusOr<runtime::DetectionFrame> VehiclePipeline::Fuse(int frame, int64_t start, const std::vector<runtime::FusedFrame>& in) {
  Impl& m = *impl_;
  V2V_ASSIGN_OR_RETURN(aggregation::Perception* p, m.Perceive(frame, start));
  V2V_ASSIGN_OR_RETURN(const std::vector<perception::ScoredDetection> dets, m.receiver->Fuse(*p, in));
  // Earlier sweeps are done; this one stays until the next Fuse, in case its Produce comes
  // after its deadline (a window shorter than the sweep period).
  m.in_flight.erase(m.in_flight.begin(), m.in_flight.lower_bound(frame));
  runtime::DetectionFrame out;
  for (const perception::ScoredDetection& d : dets) out.detections.push_back(aggregation::ToWire(d));
  return out;
}

std::vector<std::pair<std::string, double>> VehiclePipeline::StageCpuMs() const {
  std::vector<std::pair<std::string, double>> v;
  for (int s = 0; s < static_cast<int>(Stage::kCount); ++s) v.emplace_back(aggregation::kStageNames[s], impl_->times.ms[s]);
  return v;
}

runtime::RejectReason VehiclePipeline::Admit(const runtime::AnyMessage& m) const { return impl_->receiver->Admit(m); }

std::vector<std::pair<std::string, uint64_t>> VehiclePipeline::StageRuns() const {
  std::vector<std::pair<std::string, uint64_t>> v;
  for (int s = 0; s < static_cast<int>(Stage::kCount); ++s) v.emplace_back(aggregation::kStageNames[s], impl_->times.runs[s]);
  return v;
}

std::vector<runtime::SensorPoint> VehiclePipeline::SensedPoints(int64_t sweep_start_ns) const {
  std::vector<runtime::SensorPoint> out;
  auto it = impl_->own_sweeps.find(sweep_start_ns);
  if (it == impl_->own_sweeps.end()) return out;
  out.reserve(it->second.first.size());
  for (const perception::BevPoint& p : it->second.first) out.push_back({p.x, p.y, p.z, p.intensity});
  return out;
}

std::vector<std::pair<std::string, uint64_t>> VehiclePipeline::Rejections() const {
  const auto& r = impl_->receiver->rejections();
  return {r.begin(), r.end()};
}

}  // namespace v2v::vehicle
