// SampleBuilder: one single-vehicle training or evaluation sample from V2V-Sim — the BEV
// occupancy of an SDV's past 5 sweeps (ego-motion compensated into the current sweep's
// frame), its ground truth in the evaluation region, and per-object LiDAR point counts.
// Glue between sim/ and perception/ (neither depends on the other).
#pragma once

#include <vector>

#include "perception/bev_grid.h"
#include "perception/metrics.h"
#include "sim/lidar.h"
#include "sim/scene.h"

namespace v2v::perception {

struct BevSample {
  std::vector<float> bev;                      // Channels x Rows x Cols
  std::vector<GroundTruthObject> objects;      // every actor in the region but the SDV itself
  std::vector<int> actor_ids;                  // parallel to objects
  std::vector<int> points;                     // LiDAR points on each object (current sweep)
};

// Builds the sample of SDV `sdv` at frame `frame` (needs frame >= past_sweeps - 1).
BevSample BuildSample(const BevGrid& grid, const sim::Scene& scene, const sim::RayCaster& caster, int sdv, int frame,
                      int threads = 1);

}  // namespace v2v::perception
