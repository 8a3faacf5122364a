// VehicleSweeps: one vehicle's past LiDAR sweeps at a sweep start, each in its own frame
// with its world pose — what every fusion method starts from — and the BEV inputs made from
// them: the vehicle's own, and LiDAR Fusion's merge of several vehicles' sweeps. Torch-free,
// simulator-free: a live-fed node fills it from its own driver.
#pragma once

#include <vector>

#include "core/se2.h"
#include "core/sim_time.h"
#include "core/status.h"
#include "perception/bev_grid.h"

namespace v2v::aggregation {

struct VehicleSweeps {
  int actor = 0;
  SimTime start;                                          // current sweep start
  Se2 pose;                                               // world pose at `start`
  std::vector<std::vector<perception::BevPoint>> sweeps;  // sweeps[t]: t periods back, own frame
  std::vector<Se2> sweep_poses;                           // world pose of sweeps[t]
};

// The vehicle's own BEV (Channels x Rows x Cols), ego-motion compensated into its current frame.
std::vector<float> VoxelizeOwn(const perception::BevGrid& grid, const VehicleSweeps& v);

// LiDAR Fusion's input: the receiver's sweeps and every sender's, each sweep transformed
// into the receiver's current frame by the poses (senders' as given in `sender_poses`,
// which may carry noise), merged per sweep slot.
std::vector<float> VoxelizeMerged(const perception::BevGrid& grid, const VehicleSweeps& receiver,
                                  const std::vector<const VehicleSweeps*>& senders,
                                  const std::vector<Se2>& sender_poses);

// The lidar stage's training examples: the sender's current sweep through Draco (`bits`
// position bits) and back, in place; its past sweeps stay uncompressed (Draco's ~4 cm error
// at 11 bits is far below the 0.5 m voxel). Returns the coded bytes. The evaluation and the
// fleet send real LidarFrames instead, past sweeps as earlier messages (fusion_method.h).
StatusOr<size_t> DracoRoundTrip(VehicleSweeps& v, int bits);

// Sender frame in the receiver's frame from world poses: T_k_i = pose_k^-1 * pose_i.
inline Se2 RelativePose(const Se2& receiver_pose, const Se2& sender_pose) {
  return receiver_pose.inverse() * sender_pose;
}

}  // namespace v2v::aggregation
