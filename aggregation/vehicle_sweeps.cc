#include "aggregation/vehicle_sweeps.h"

#include <algorithm>

#include "compression/draco_lidar_codec.h"

namespace v2v::aggregation {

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
