// Pose6 (the wire's world pose: position + unit quaternion) <-> core's Se3 / Se2, and the
// relative pose the node hands its processor: every place that turns a header pose into a
// transform uses these, so the offline path (`v2v eval`, `--verify`) computes bit for bit
// what a node computes from the same header.
#pragma once

#include "core/se2.h"
#include "core/se3.h"
#include "runtime/messages.h"

namespace v2v::runtime {

Pose6 ToPose6(const Se3& s);
Pose6 ToPose6(const Se2& p);
Se3 FromPose6(const Pose6& p);
inline Se2 ToSe2(const Pose6& p) { return FromPose6(p).ToSe2(); }

// The sender's frame in the receiver's frame, T_receiver^-1 * T_sender, as a FusedFrame carries it.
Pose6 RelativePose6(const Se2& receiver_pose, const Pose6& sender_pose);

}  // namespace v2v::runtime
