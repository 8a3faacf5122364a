#include "runtime/pose6.h"

namespace v2v::runtime {

Pose6 ToPose6(const Se3& s) {
  const Eigen::Quaterniond& q = s.rotation();
  return {s.translation().x(), s.translation().y(), s.translation().z(), q.w(), q.x(), q.y(), q.z()};
}

Pose6 ToPose6(const Se2& p) { return ToPose6(Se3::FromSe2(p)); }

Se3 FromPose6(const Pose6& p) { return Se3(Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz), Eigen::Vector3d(p.x, p.y, p.z)); }

Pose6 RelativePose6(const Se2& receiver_pose, const Pose6& sender_pose) {
  return ToPose6(Se3::FromSe2(receiver_pose).inverse() * FromPose6(sender_pose));
}

}  // namespace v2v::runtime
