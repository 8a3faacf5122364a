// Spinning LiDAR simulation: ray casting against the ground, buildings and vehicles, with
// range noise, dropout and a rolling shutter.
//
// Column c of a sweep that starts at time t0 fires at t0 + c / columns / rotation_hz and
// sees every actor (and the sensor's own vehicle) where it is at that instant, so fast
// actors are smeared along their motion as on a real spinning sensor. Points are
// expressed in the SDV's vehicle frame at sweep start (x forward, y left, z up from the
// ground under the vehicle centre): the sensor's own motion during the sweep is
// compensated with its true pose, the actors' motion is not.
//
// Speed: all beams of one column share one vertical plane, so the caster walks a 2D grid
// of static boxes once per column, culls moving actors with a bounding circle, and then
// solves each beam analytically (a line in (range, z) against box slabs and the ground).
// Results do not depend on the thread count: every ray draws its noise from a hash of
// (scene seed, SDV, sweep start, column, beam), and columns are written in order.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/se3.h"
#include "core/sim_time.h"
#include "sim/scene.h"

namespace v2v::sim {

constexpr int32_t kHitGround = -1;
constexpr int32_t kHitBuilding = -2;

struct LidarPoint {
  float x = 0, y = 0, z = 0;  // metres, SDV frame at sweep start
  float intensity = 0;        // [0, 1]
  float time_s = 0;           // firing time relative to sweep start
  int32_t hit = 0;            // ground-truth hit: actor id >= 0, kHitGround, kHitBuilding
};

struct LidarSweep {
  int sdv = 0;
  SimTime start;
  Se3 pose;  // SDV vehicle frame at sweep start, in the world frame
  int64_t rays = 0;  // rays cast (beams x columns)
  std::vector<LidarPoint> points;
};

class RayCaster {
 public:
  // Indexes the scene's static geometry (buildings, parked vehicles). `scene` must outlive this.
  explicit RayCaster(const Scene& scene);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Casts one full sweep of SDV `sdv` starting at `start`, on `threads` threads (>= 1).
  LidarSweep Cast(int sdv, SimTime start, int threads = 1) const;
  // The sweep of SDV `sdv` for frame `frame`, starting at the SDV's own trigger time.
  LidarSweep CastFrame(int sdv, int frame, int threads = 1) const {
    return Cast(sdv, scene_.SweepStart(sdv, frame), threads);
  }

 private:
  struct Impl;
  const Scene& scene_;
  std::unique_ptr<Impl> impl_;
};

// Number of points of `sweep` that hit each actor (index = actor id).
std::vector<int> PointsPerActor(const LidarSweep& sweep, size_t num_actors);

}  // namespace v2v::sim
