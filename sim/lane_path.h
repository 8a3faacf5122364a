// LanePath: a drivable centreline piece, a straight segment or a circular arc, queried by
// arclength. Lanes are lines; turns through an intersection are quarter arcs.
#pragma once

#include <Eigen/Core>

#include "core/se2.h"

namespace v2v::sim {

struct LanePath {
  enum class Kind { kLine, kArc };
  Kind kind = Kind::kLine;
  double length = 0.0;
  // Line: start point and heading.
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double heading = 0.0;
  // Arc: centre, radius, polar angle of the start point, +1 counter-clockwise (left turn),
  // -1 clockwise (right turn).
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double phi0 = 0.0;
  double sign = 1.0;

  static LanePath Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b);
  // Quarter arc from `a` (tangent `heading_a`) turning left (sign +1) or right (-1) about `center`.
  static LanePath Arc(const Eigen::Vector2d& center, const Eigen::Vector2d& a, double sign);

  // Pose (position + tangent heading) at arclength s, clamped to [0, length].
  Se2 PoseAt(double s) const;
  // Curvature radius (infinity for lines).
  double TurnRadius() const;
};

}  // namespace v2v::sim
