// FusionExample: one receiving SDV and its senders at one frame of V2V-Sim, as the network
// would receive them — each vehicle's past sweeps (in its own frame, with world poses), the
// senders' sweeps taken `delay_s` before the receiver's, and the receiver's ground truth.
// Glue between sim/ and the fusion methods (torch-free); every method (No Fusion, LiDAR
// Fusion, Output Fusion, V2VNet) is fed from the same example.
#pragma once

#include <cstdint>
#include <vector>

#include "aggregation/vehicle_sweeps.h"
#include "core/sim_time.h"
#include "core/status.h"
#include "perception/bev_grid.h"
#include "perception/metrics.h"
#include "sim/lidar.h"
#include "sim/scene.h"

namespace v2v::aggregation {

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

}  // namespace v2v::aggregation
