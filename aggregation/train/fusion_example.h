// FusionExample: one receiving SDV and its senders at one frame of V2V-Sim, as the network
// would receive them — each vehicle's past sweeps (in its own frame, with world poses), the
// senders' sweeps taken `delay_s` before the receiver's, and the receiver's ground truth.
// Glue between sim/ and the fusion methods (torch-free); every method (No Fusion, LiDAR
// Fusion, Output Fusion, V2VNet) is fed from the same example.
#pragma once

#include <cstdint>
#include <vector>

#include "core/se2.h"
#include "core/status.h"
#include "core/sim_time.h"
#include "perception/bev_grid.h"
#include "perception/metrics.h"
#include "sim/lidar.h"
#include "sim/scene.h"

namespace v2v::aggregation {

struct VehicleSweeps {
  int actor = 0;
  SimTime start;                                          // current sweep start
  Se2 pose;                                               // world pose at `start`
  std::vector<std::vector<perception::BevPoint>> sweeps;  // sweeps[t]: t periods back, own frame
  std::vector<Se2> sweep_poses;                           // world pose of sweeps[t]
};

struct FusionExample {
  uint64_t seed = 0;
  int frame = 0;
  std::vector<int> sdvs;  // receiver and senders (excluded from scoring)
  VehicleSweeps receiver;
  std::vector<VehicleSweeps> senders;
  std::vector<double> delay_s;  // per sender: receiver start - sender start
  // Receiver's ground truth (region of its frame) with LiDAR points per object: from its own
  // current sweep and the most from any single SDV's current sweep.
  std::vector<perception::GroundTruthObject> objects;
  std::vector<int> actor_ids, points_ego, points_any;
  std::vector<uint8_t> is_sdv;  // 1: an SDV of this example (not scored)
  RotatedBox receiver_box;      // the receiver's own footprint in its frame (not scored either)
  std::vector<double> speed_mps;  // ground-truth speed of each object
};

// Sweeps of `actor` for sweep starts start, start - period, ... (grid.past_sweeps of them).
// `hits` (optional) receives the current sweep's points per actor.
VehicleSweeps CastVehicle(const perception::BevGrid& grid, const sim::Scene& scene, const sim::RayCaster& caster,
                          int actor, SimTime start, int threads, std::vector<int>* hits = nullptr);

// The receiver sweeps at its own sweep start of `frame`; sender i at that start - delays[i].
FusionExample BuildFusionExample(const perception::BevGrid& grid, const sim::Scene& scene, const sim::RayCaster& caster,
                                 int receiver, int frame, const std::vector<int>& senders,
                                 const std::vector<double>& delays, int threads);

// The vehicle's own BEV (Channels x Rows x Cols), ego-motion compensated into its current frame.
std::vector<float> VoxelizeOwn(const perception::BevGrid& grid, const VehicleSweeps& v);

// LiDAR Fusion's input: the receiver's sweeps and every sender's, each sweep transformed
// into the receiver's current frame by the poses (senders' as given in `sender_poses`,
// which may carry noise), merged per sweep slot.
std::vector<float> VoxelizeMerged(const perception::BevGrid& grid, const VehicleSweeps& receiver,
                                  const std::vector<const VehicleSweeps*>& senders,
                                  const std::vector<Se2>& sender_poses);

// A LiDAR Fusion message: the sender's current sweep through Draco (`bits` position bits)
// and back, in place (the receiver fuses what it decodes). Its past sweeps were earlier
// messages and are used as sent uncompressed: Draco's ~4 cm error at 11 bits is far below
// the 0.5 m voxel. Returns the message's bytes. Used by the evaluation and the lidar stage.
StatusOr<size_t> DracoRoundTrip(VehicleSweeps& v, int bits);

// Sender frame in the receiver's frame from world poses: T_k_i = pose_k^-1 * pose_i.
inline Se2 RelativePose(const Se2& receiver_pose, const Se2& sender_pose) {
  return receiver_pose.inverse() * sender_pose;
}

}  // namespace v2v::aggregation
