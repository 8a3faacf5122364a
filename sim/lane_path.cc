#include "sim/lane_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/angle.h"

namespace v2v::sim {

LanePath LanePath::Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  LanePath p;
  p.kind = Kind::kLine;
  p.start = a;
  p.length = (b - a).norm();
  p.heading = std::atan2(b.y() - a.y(), b.x() - a.x());
  return p;
}

LanePath LanePath::Arc(const Eigen::Vector2d& center, const Eigen::Vector2d& a, double sign) {
  LanePath p;
  p.kind = Kind::kArc;
  p.center = center;
  p.radius = (a - center).norm();
  p.phi0 = std::atan2(a.y() - center.y(), a.x() - center.x());
  p.sign = sign;
  p.length = p.radius * kPi / 2.0;
  p.start = a;
  p.heading = WrapAngle(p.phi0 + sign * kPi / 2.0);
  return p;
}

Se2 LanePath::PoseAt(double s) const {
  s = std::clamp(s, 0.0, length);
  if (kind == Kind::kLine) {
    return Se2(start + s * Eigen::Vector2d(std::cos(heading), std::sin(heading)), heading);
  }
  const double phi = phi0 + sign * s / radius;
  return Se2(center + radius * Eigen::Vector2d(std::cos(phi), std::sin(phi)), phi + sign * kPi / 2.0);
}

double LanePath::TurnRadius() const {
  return kind == Kind::kArc ? radius : std::numeric_limits<double>::infinity();
}

}  // namespace v2v::sim
