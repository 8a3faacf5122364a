// Se3: a 6-DoF rigid transform, the full pose a vehicle publishes with its features.
//
// Same subscript convention as Se2 (p_a = T_a_b * p_b). Rotation is stored as a unit
// quaternion. ToSe2() projects onto the ground plane (x, y, yaw), which is how BEV
// modules consume a 6-DoF pose.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/se2.h"

namespace v2v {

class Se3 {
 public:
  Se3() = default;
  Se3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : q_(q.normalized()), t_(t) {}

  // Extrinsic roll (about x), then pitch (about y), then yaw (about z): R = Rz * Ry * Rx.
  static Se3 FromXyzRpy(double x, double y, double z, double roll, double pitch, double yaw) {
    const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
    return Se3(q, Eigen::Vector3d(x, y, z));
  }
  static Se3 FromSe2(const Se2& p, double z = 0.0) { return FromXyzRpy(p.x(), p.y(), z, 0, 0, p.heading()); }

  const Eigen::Quaterniond& rotation() const { return q_; }
  const Eigen::Vector3d& translation() const { return t_; }
  // Yaw of the rotated x axis projected onto the ground plane.
  double yaw() const {
    const Eigen::Vector3d fx = q_ * Eigen::Vector3d::UnitX();
    return std::atan2(fx.y(), fx.x());
  }
  Se2 ToSe2() const { return Se2(t_.x(), t_.y(), yaw()); }

  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return q_ * p + t_; }
  Se3 operator*(const Se3& o) const { return Se3(q_ * o.q_, q_ * o.t_ + t_); }
  Se3 inverse() const {
    const Eigen::Quaterniond qi = q_.conjugate();
    return Se3(qi, -(qi * t_));
  }

 private:
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
};

}  // namespace v2v
