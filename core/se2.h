// Se2: a rigid transform in the plane (x, y, heading), the BEV pose of a vehicle.
//
// A pose T_a_b maps points in frame b to frame a: p_a = T_a_b * p_b. Composition follows
// the subscripts: T_a_c = T_a_b * T_b_c. Heading is counter-clockwise from +x, in
// (-pi, pi] after every operation.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "core/angle.h"

namespace v2v {

class Se2 {
 public:
  Se2() = default;
  Se2(double x, double y, double heading) : t_(x, y), heading_(WrapAngle(heading)) {}
  Se2(const Eigen::Vector2d& t, double heading) : t_(t), heading_(WrapAngle(heading)) {}

  double x() const { return t_.x(); }
  double y() const { return t_.y(); }
  double heading() const { return heading_; }
  const Eigen::Vector2d& translation() const { return t_; }
  Eigen::Matrix2d rotation() const {
    const double c = std::cos(heading_), s = std::sin(heading_);
    Eigen::Matrix2d r;
    r << c, -s, s, c;
    return r;
  }

  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const { return rotation() * p + t_; }
  Se2 operator*(const Se2& o) const { return Se2(rotation() * o.t_ + t_, heading_ + o.heading_); }
  Se2 inverse() const { return Se2(-(rotation().transpose() * t_), -heading_); }

  // Linear interpolation of translation, shortest-arc interpolation of heading; u in [0, 1].
  static Se2 Interpolate(const Se2& a, const Se2& b, double u) {
    return Se2(a.t_ + u * (b.t_ - a.t_), LerpAngle(a.heading_, b.heading_, u));
  }

 private:
  Eigen::Vector2d t_ = Eigen::Vector2d::Zero();
  double heading_ = 0.0;
};

}  // namespace v2v
