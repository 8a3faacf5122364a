// Ground-truth labels of one frame, in the ego's frame — what detectors are scored against.
//
// The label time of frame k is the ego's sweep start for that frame; boxes are where the
// actors are then, `past` holds the centre at -0.1 ... -0.5 s and `future` the 3 s forecast
// target (waypoints every 0.5 s, core/trajectory.h). The evaluation region is
// x in [-100, 100] m, y in [-40, 40] m of the ego frame (DESIGN.md); objects with zero
// LiDAR points are included; SDVs are flagged so scorers can exclude them.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rotated_box.h"
#include "core/se2.h"
#include "core/trajectory.h"
#include "sim/scene.h"

namespace v2v::sim {

struct EvalRegion {
  double x_half = 100.0;
  double y_half = 40.0;
  bool Contains(const Eigen::Vector2d& p) const { return std::abs(p.x()) <= x_half && std::abs(p.y()) <= y_half; }
};

constexpr int kNumPastPoses = 5;

struct ObjectLabel {
  int actor = 0;
  VehicleClass cls = VehicleClass::kCar;
  bool parked = false;
  bool is_sdv = false;  // excluded from scoring
  RotatedBox box;       // ego frame
  double height = 0.0;
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // ego frame, m/s
  std::array<Eigen::Vector2d, kNumPastPoses> past{};   // centre at -0.1 s ... -0.5 s
  Trajectory future;                                   // centre at +0.5 s ... +3 s
  int points_ego = -1;  // LiDAR points from the ego's own sweep (-1: not computed)
  int points_any = -1;  // most points from any single SDV's sweep (-1: not computed)
};

struct FrameLabels {
  uint64_t seed = 0;
  int frame = 0;
  int ego = 0;
  SimTime time;  // ego sweep start
  Se2 ego_pose;  // world frame
  RotatedBox ego_box;  // the ego's own footprint in its frame: in every scorer's ignore set
  std::vector<int> sdvs;
  std::vector<ObjectLabel> objects;
};

// An actor's box in its own frame (centred at its pose, heading 0): what a receiving SDV
// knows of its own footprint (perception/own_footprint.h).
RotatedBox OwnFootprint(const Scene& scene, int actor);

// Labels of every actor (except the ego) whose centre lies in `region` at the ego's sweep
// start of `frame`. Actors listed in `sdvs` are flagged is_sdv; the ego's own box is
// `ego_box`, not an object.
FrameLabels LabelFrame(const Scene& scene, int frame, int ego, const std::vector<int>& sdvs,
                       const EvalRegion& region = EvalRegion());

// Fills points_ego / points_any from per-SDV hit counts (counts[i] belongs to sdvs[i];
// the ego must be among them).
void AttachVisibility(FrameLabels& labels, const std::vector<std::vector<int>>& counts);

// JSON text of the labels (documented in docs/dataset.md).
std::string LabelsToJson(const FrameLabels& labels);

}  // namespace v2v::sim
