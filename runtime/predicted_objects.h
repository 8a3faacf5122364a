// A vehicle's fused detections as Autoware PredictedObjects (autoware_msgs 1.12), what a ROS 2
// stack's planning consumes. Autoware publishes them in the map frame and its planners do
// not transform them, so by default each box goes from the receiver's frame into the world
// frame of its pose (header.pose of the DetectionFrame: the sensor's world / map frame;
// frame_id "map"); with world_frame false they stay in the vehicle frame ("base_link").
// Per detection:
//   pose         box centre (z at half the nominal height); orientation the box heading as a
//                yaw quaternion;
//   shape        BOUNDING_BOX, dimensions length x width x nominal height (v2v's boxes are BEV);
//   class        CAR, probability 1 (the detector finds vehicles only); existence_probability =
//                the detection score;
//   twist        from the forecast's first step, in the object's frame (x along its heading);
//   path         one PredictedPath, confidence 1, time_step = the forecast step (0.5 s): the
//                current pose then the 6 waypoints (+0.5 ... +3.0 s), each facing along its
//                segment (a segment under 5 cm keeps the previous heading);
//   object_id    (sender, seq, index) in the UUID's bytes: unique per sweep, not a track id.
// Covariances are zero (not estimated). The header stamp is the sweep start on the source's
// clock (sim time in emulation, as ROS 2 does with use_sim_time).
#pragma once

#include <cstdint>
#include <string>

#include "runtime/messages.h"

namespace v2v::runtime {

struct PredictedObjectsOptions {
  bool world_frame = true;          // map frame (Autoware's); false: the vehicle's own frame
  std::string world_frame_id = "map";
  std::string vehicle_frame_id = "base_link";
  double object_height_m = 1.6;
  double waypoint_step_s = 0.5;  // Detection::waypoints spacing
  // Boxes scored below this are left out. 0 publishes every box, as v2v_detections does
  // (what AP is scored on); a planner wants an operating point chosen on val.
  double min_score = 0;
};

ros2::PredictedObjects ToPredictedObjects(const DetectionFrame& frame, const PredictedObjectsOptions& options = {});

}  // namespace v2v::runtime
