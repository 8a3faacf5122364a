#include "vehicle/sim_sensor_source.h"

#include <algorithm>
#include <set>
#include <string>

#include "sim/labels.h"
#include "sim/lidar.h"

namespace v2v::vehicle {

struct SimSensorSource::Impl {
  const sim::Scene* scene = nullptr;
  int actor = 0;
  int threads = 1;
  int64_t period_ns = 0;
  std::vector<runtime::SweepSlot> schedule;
  std::unique_ptr<sim::RayCaster> caster;
};

StatusOr<std::unique_ptr<SimSensorSource>> SimSensorSource::Create(const sim::Scene& scene, int actor, int first_frame,
                                                                   int num_frames, int threads) {
  if (actor < 0 || static_cast<size_t>(actor) >= scene.actors.size())
    return InvalidArgumentError("sensor: vehicle " + std::to_string(actor) + " is not in the scene");
  if (scene.actors[static_cast<size_t>(actor)].parked)
    return InvalidArgumentError("sensor: vehicle " + std::to_string(actor) + " is parked");
  if (num_frames < 1 || first_frame < 0 || first_frame + num_frames > scene.NumFrames())
    return InvalidArgumentError("sensor: frames [" + std::to_string(first_frame) + ", " +
                                std::to_string(first_frame + num_frames) + ") are outside the snippet");
  if (threads < 1) return InvalidArgumentError("sensor: threads must be >= 1");
  std::unique_ptr<SimSensorSource> s(new SimSensorSource());
  s->impl_ = std::make_unique<Impl>();
  Impl& m = *s->impl_;
  m.scene = &scene;
  m.actor = actor;
  m.threads = threads;
  m.period_ns = scene.config.FramePeriodNs();
  for (int k = first_frame; k < first_frame + num_frames; ++k) m.schedule.push_back({k, scene.SweepStart(actor, k).ns()});
  m.caster = std::make_unique<sim::RayCaster>(scene);
  return s;
}

SimSensorSource::~SimSensorSource() = default;

int64_t SimSensorSource::SweepPeriodNs() const { return impl_->period_ns; }

const std::vector<runtime::SweepSlot>& SimSensorSource::Schedule() const { return impl_->schedule; }

Se2 SimSensorSource::EgoPose(int64_t t_ns) const {
  return impl_->scene->actors.at(static_cast<size_t>(impl_->actor)).track.PoseAt(SimTime::FromNanoseconds(t_ns));
}

StatusOr<runtime::SensorSweep> SimSensorSource::Sweep(int64_t start_ns) {
  const sim::LidarSweep sw = impl_->caster->Cast(impl_->actor, SimTime::FromNanoseconds(start_ns), impl_->threads);
  runtime::SensorSweep out;
  out.start_ns = start_ns;
  out.pose = sw.pose.ToSe2();
  out.points.reserve(sw.points.size());
  for (const sim::LidarPoint& p : sw.points) out.points.push_back({p.x, p.y, p.z, p.intensity});
  return out;
}

RotatedBox SimSensorSource::EgoFootprint() const { return sim::OwnFootprint(*impl_->scene, impl_->actor); }

StatusOr<std::unique_ptr<PrerenderedSimSensor>> PrerenderedSimSensor::Create(std::unique_ptr<SimSensorSource> live, int past_sweeps) {
  if (!live) return InvalidArgumentError("prerender: no sensor");
  std::unique_ptr<PrerenderedSimSensor> p(new PrerenderedSimSensor());
  std::set<int64_t> starts;
  for (const runtime::SweepSlot& slot : live->Schedule())
    for (int k = 0; k < std::max(1, past_sweeps); ++k) starts.insert(slot.start_ns - k * live->SweepPeriodNs());
  for (int64_t start : starts) {
    V2V_ASSIGN_OR_RETURN(runtime::SensorSweep sweep, live->Sweep(start));
    p->cast_.emplace(start, std::move(sweep));
  }
  p->cast_count_ = p->cast_.size();
  p->live_ = std::move(live);
  return p;
}

StatusOr<runtime::SensorSweep> PrerenderedSimSensor::Sweep(int64_t start_ns) {
  auto it = cast_.find(start_ns);
  if (it == cast_.end()) return live_->Sweep(start_ns);
  runtime::SensorSweep s = std::move(it->second);
  cast_.erase(it);
  return s;
}

}  // namespace v2v::vehicle
