// ActorTrack: an actor's ground-truth motion, sampled on a fixed tick from before the
// snippet's first frame (for past sweeps) to past its last frame plus the 3 s horizon.
//
// PoseAt(t) interpolates between ticks (linear position, shortest-arc heading), which is
// what the rolling-shutter LiDAR uses to place an actor at each column's firing time.
// Times outside the sampled span clamp to the ends.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/se2.h"
#include "core/sim_time.h"

namespace v2v::sim {

class ActorTrack {
 public:
  ActorTrack() = default;
  // A static actor (parked): one pose for all time.
  explicit ActorTrack(const Se2& pose) : t0_ns_(0), dt_ns_(1), poses_{pose}, speeds_{0.0f} {}
  ActorTrack(SimTime t0, SimDuration dt) : t0_ns_(t0.ns()), dt_ns_(dt.ns()) {}

  void Append(const Se2& pose, double speed) {
    poses_.push_back(pose);
    speeds_.push_back(static_cast<float>(speed));
  }

  bool IsStatic() const { return poses_.size() <= 1; }
  size_t size() const { return poses_.size(); }
  SimTime start() const { return SimTime::FromNanoseconds(t0_ns_); }
  SimTime end() const { return SimTime::FromNanoseconds(t0_ns_ + dt_ns_ * static_cast<int64_t>(poses_.size() - 1)); }

  Se2 PoseAt(SimTime t) const {
    if (poses_.size() <= 1) return poses_.empty() ? Se2() : poses_[0];
    const int64_t rel = t.ns() - t0_ns_;
    if (rel <= 0) return poses_.front();
    const int64_t i = rel / dt_ns_;
    if (i >= static_cast<int64_t>(poses_.size()) - 1) return poses_.back();
    const double u = static_cast<double>(rel - i * dt_ns_) / static_cast<double>(dt_ns_);
    return Se2::Interpolate(poses_[static_cast<size_t>(i)], poses_[static_cast<size_t>(i + 1)], u);
  }
  // World-frame velocity (m/s) at t: speed along the interpolated heading.
  Eigen::Vector2d VelocityAt(SimTime t) const {
    if (poses_.size() <= 1) return Eigen::Vector2d::Zero();
    const int64_t rel = std::max<int64_t>(0, t.ns() - t0_ns_);
    const size_t i = std::min<size_t>(static_cast<size_t>(rel / dt_ns_), speeds_.size() - 1);
    const double h = PoseAt(t).heading();
    return static_cast<double>(speeds_[i]) * Eigen::Vector2d(std::cos(h), std::sin(h));
  }

 private:
  int64_t t0_ns_ = 0;
  int64_t dt_ns_ = 1;
  std::vector<Se2> poses_;
  std::vector<float> speeds_;
};

}  // namespace v2v::sim
