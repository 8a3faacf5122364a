#include "aggregation/train/fusion_example.h"

#include <algorithm>

#include "compression/draco_lidar_codec.h"
#include "sim/labels.h"

namespace v2v::aggregation {
namespace {

SimDuration SweepPeriod(const sim::Scene& scene) {
  return SimDuration::Nanoseconds(1'000'000'000LL / scene.config.snippet.frame_rate_hz);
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

StatusOr<size_t> DracoRoundTrip(VehicleSweeps& v, int bits) {
  std::vector<compression::LidarPoint> pts;
  pts.reserve(v.sweeps[0].size());
  for (const auto& p : v.sweeps[0]) pts.push_back({p.x, p.y, p.z, p.intensity});
  compression::DracoOptions dopt;
  dopt.position_bits = bits;
  V2V_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, compression::EncodeLidarDraco(pts, dopt));
  V2V_ASSIGN_OR_RETURN(const std::vector<compression::LidarPoint> back, compression::DecodeLidarDraco(bytes.data(), bytes.size()));
  v.sweeps[0].clear();
  for (const auto& p : back) v.sweeps[0].push_back({p.x, p.y, p.z, p.intensity});
  return bytes.size();
}

std::vector<float> VoxelizeOwn(const perception::BevGrid& grid, const VehicleSweeps& v) {
  std::vector<perception::SweepView> views;
  const Se2 inv = v.pose.inverse();
  for (size_t t = 0; t < v.sweeps.size(); ++t) views.push_back({v.sweeps[t].data(), v.sweeps[t].size(), inv * v.sweep_poses[t]});
  std::vector<float> bev(static_cast<size_t>(grid.Channels()) * grid.Rows() * grid.Cols());
  perception::Voxelize(grid, views, bev.data());
  return bev;
}

std::vector<float> VoxelizeMerged(const perception::BevGrid& grid, const VehicleSweeps& receiver,
                                  const std::vector<const VehicleSweeps*>& senders, const std::vector<Se2>& sender_poses) {
  const size_t slots = receiver.sweeps.size();
  std::vector<std::vector<perception::BevPoint>> merged(slots);
  const Se2 inv = receiver.pose.inverse();
  auto add = [&](const VehicleSweeps& v, const Se2& reported_pose) {
    for (size_t t = 0; t < std::min(slots, v.sweeps.size()); ++t) {
      // Sweep t in the vehicle's current frame (its own odometry), then into the receiver's.
      const Se2 T = inv * reported_pose * v.pose.inverse() * v.sweep_poses[t];
      const Eigen::Matrix2d R = T.rotation();
      for (const perception::BevPoint& p : v.sweeps[t]) {
        const Eigen::Vector2d q = R * Eigen::Vector2d(p.x, p.y) + T.translation();
        merged[t].push_back({static_cast<float>(q.x()), static_cast<float>(q.y()), p.z, p.intensity});
      }
    }
  };
  add(receiver, receiver.pose);
  for (size_t i = 0; i < senders.size(); ++i) add(*senders[i], sender_poses[i]);
  std::vector<perception::SweepView> views;
  for (const auto& m : merged) views.push_back({m.data(), m.size(), Se2()});
  std::vector<float> bev(static_cast<size_t>(grid.Channels()) * grid.Rows() * grid.Cols());
  perception::Voxelize(grid, views, bev.data());
  return bev;
}

}  // namespace v2v::aggregation
