// Hand-built scenes for LiDAR tests: an empty flat world with actors placed exactly.
#pragma once

#include "sim/scene.h"

namespace v2v::sim::testing {

inline Scene EmptyScene() {
  Scene s;
  s.seed = 7;
  s.config.sdv.max_trigger_offset_s = 0.0;
  s.city.min_corner = Eigen::Vector2d(-200, -200);
  s.city.max_corner = Eigen::Vector2d(200, 200);
  return s;
}

inline VehicleShape BoxShape(double l, double w, double h) {
  VehicleShape v;
  v.length = l, v.width = w, v.height = h;
  v.parts.push_back({0.0, l, w, 0.0, h});
  return v;
}

// Adds an actor; a moving one travels at `velocity` from `pose` over [-1 s, 5 s].
inline int AddActor(Scene& s, const Se2& pose, const VehicleShape& shape, bool parked,
                    Eigen::Vector2d velocity = Eigen::Vector2d::Zero()) {
  Actor a;
  a.id = static_cast<int>(s.actors.size());
  a.parked = parked;
  a.shape = shape;
  if (parked) {
    a.track = ActorTrack(pose);
  } else {
    a.track = ActorTrack(SimTime::FromSeconds(-1.0), SimDuration::Milliseconds(50));
    for (int k = 0; k <= 120; ++k) {
      const double t = -1.0 + 0.05 * k;
      a.track.Append(Se2(pose.translation() + velocity * t, pose.heading()), velocity.norm());
    }
  }
  s.actors.push_back(a);
  return a.id;
}

}  // namespace v2v::sim::testing
