// Trajectory: a motion forecast, the waypoints of an object's centre every 0.5 s up to 3 s.
//
// Waypoint i (0-based) is the position at t0 + (i + 1) * kWaypointStep, in the same frame
// as the object's box at t0. This is the shape the forecast head predicts and the metric
// (l2 at 1/2/3 s = waypoints 1, 3, 5) scores.
#pragma once

#include <Eigen/Core>
#include <array>

#include "core/sim_time.h"

namespace v2v {

constexpr int kNumWaypoints = 6;
constexpr double kWaypointStepSeconds = 0.5;
inline SimDuration WaypointStep() { return SimDuration::Milliseconds(500); }

struct Trajectory {
  std::array<Eigen::Vector2d, kNumWaypoints> waypoints{};

  // Centre displacement at horizon `seconds` (must be a multiple of 0.5 in (0, 3]).
  const Eigen::Vector2d& At(double seconds) const {
    const int i = static_cast<int>(seconds / kWaypointStepSeconds + 0.5) - 1;
    return waypoints[static_cast<size_t>(i < 0 ? 0 : (i >= kNumWaypoints ? kNumWaypoints - 1 : i))];
  }
};

// l2 distance between two forecasts at waypoint index i.
inline double WaypointError(const Trajectory& a, const Trajectory& b, int i) {
  return (a.waypoints[static_cast<size_t>(i)] - b.waypoints[static_cast<size_t>(i)]).norm();
}

}  // namespace v2v
