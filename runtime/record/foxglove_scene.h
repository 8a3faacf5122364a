// Foxglove's visualisation messages, JSON-encoded (the `json` message encoding Foxglove reads
// for its foxglove.* schemas), from what a node publishes: a SceneUpdate of the fused objects
// — each box a cube coloured by score, its 3 s forecast a line strip — in the map frame, taken
// from the PredictedObjects conversion (runtime/predicted_objects.h: one world transform), and
// a FrameTransform map -> vehicle_<id>, the ground truth as a SceneUpdate of boxes, and a
// (downsampled) PointCloud of the vehicle's sweep. Every field of the schemas is present, as
// @foxglove/schemas' JSON schemas require (checked by tests/mcap/js/read_mcap.mjs).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rotated_box.h"
#include "core/se2.h"
#include "runtime/node/sensor_source.h"
#include "runtime/ros2_messages.h"

namespace v2v::runtime {

// foxglove.SceneUpdate: one entity `entity_id` (replacing the previous one of that id).
std::string SceneUpdateJson(const ros2::PredictedObjects& objects, const std::string& entity_id);
// foxglove.FrameTransform: `child` in `parent` at stamp_ns.
std::string FrameTransformJson(int64_t stamp_ns, const std::string& parent, const std::string& child, const Se2& pose);

// One ground-truth object: its box in the frame the scene names, its height, and whether it is
// another SDV (scorers ignore those; drawn apart).
struct GroundTruthBox {
  RotatedBox box;
  double height = 1.6;
  bool is_sdv = false;
};

// foxglove.SceneUpdate of ground truth: translucent green cubes (SDVs cyan), entity `entity_id`.
std::string GroundTruthSceneJson(int64_t stamp_ns, const std::string& frame_id, const std::vector<GroundTruthBox>& boxes,
                                 const std::string& entity_id);
// foxglove.PointCloud: x, y, z, intensity as float32 in `frame_id`; every k-th point so that at
// most `max_points` remain.
std::string PointCloudJson(int64_t stamp_ns, const std::string& frame_id, const std::vector<SensorPoint>& points,
                           size_t max_points);

// The JSON schemas written into a recording for these channels (the name is what Foxglove
// matches; the schema states the fields these messages carry).
extern const char* const kSceneUpdateSchema;
extern const char* const kFrameTransformSchema;
extern const char* const kPointCloudSchema;

}  // namespace v2v::runtime
