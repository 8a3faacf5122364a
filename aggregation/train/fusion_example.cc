#include "aggregation/train/fusion_example.h"

#include <algorithm>

#include "sim/labels.h"

namespace v2v::aggregation {
namespace {

SimDuration SweepPeriod(const sim::Scene& scene) {
  return SimDuration::Nanoseconds(scene.config.FramePeriodNs());
}

}  // namespace

VehicleSweeps CastVehicle(const perception::BevGrid& grid, const sim::Scene& scene, const sim::RayCaster& caster,
                          int actor, SimTime start, int threads, std::vector<int>* hits) {
  VehicleSweeps v;
  v.actor = actor;
  v.start = start;
  for (int t = 0; t < grid.past_sweeps; ++t) {
    const sim::LidarSweep sw = caster.Cast(actor, start - SweepPeriod(scene) * t, threads);
    std::vector<perception::BevPoint> pts;
    pts.reserve(sw.points.size());
    for (const sim::LidarPoint& p : sw.points) pts.push_back({p.x, p.y, p.z, p.intensity});
    v.sweeps.push_back(std::move(pts));
    v.sweep_poses.push_back(sw.pose.ToSe2());
    if (t == 0) {
      v.pose = v.sweep_poses[0];
      if (hits) *hits = sim::PointsPerActor(sw, scene.actors.size());
    }
  }
  return v;
}

FusionExample BuildFusionExample(const perception::BevGrid& grid, const sim::Scene& scene, const sim::RayCaster& caster,
                                 int receiver, int frame, const std::vector<int>& senders,
                                 const std::vector<double>& delays, int threads) {
  FusionExample e;
  e.seed = scene.seed;
  e.frame = frame;
  e.sdvs.push_back(receiver);
  e.sdvs.insert(e.sdvs.end(), senders.begin(), senders.end());
  std::vector<int> ego_hits;
  e.receiver = CastVehicle(grid, scene, caster, receiver, scene.SweepStart(receiver, frame), threads, &ego_hits);
  std::vector<int> any_hits = ego_hits;
  for (size_t i = 0; i < senders.size(); ++i) {
    const double d = i < delays.size() ? delays[i] : 0.0;
    std::vector<int> hits;
    e.senders.push_back(CastVehicle(grid, scene, caster, senders[i], e.receiver.start - SimDuration::Seconds(d), threads, &hits));
    e.delay_s.push_back(d);
    for (size_t a = 0; a < hits.size() && a < any_hits.size(); ++a) any_hits[a] = std::max(any_hits[a], hits[a]);
  }
  const sim::FrameLabels labels = sim::LabelFrame(scene, frame, receiver, e.sdvs);
  e.receiver_box = labels.ego_box;
  for (const sim::ObjectLabel& o : labels.objects) {
    e.objects.push_back({o.box, o.future});
    e.actor_ids.push_back(o.actor);
    e.points_ego.push_back(ego_hits[static_cast<size_t>(o.actor)]);
    e.points_any.push_back(any_hits[static_cast<size_t>(o.actor)]);
    e.is_sdv.push_back(o.is_sdv ? 1 : 0);
    e.speed_mps.push_back(o.velocity.norm());
  }
  return e;
}

}  // namespace v2v::aggregation
