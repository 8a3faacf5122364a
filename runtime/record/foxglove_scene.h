// Foxglove's visualisation messages, JSON-encoded (the `json` message encoding Foxglove reads
// for its foxglove.* schemas), from what a node publishes: a SceneUpdate of the fused objects
// — each box a cube coloured by score, its 3 s forecast a line strip — in the map frame, taken
// from the PredictedObjects conversion (runtime/predicted_objects.h: one world transform), and
// a FrameTransform map -> vehicle_<id>. Every field of the schemas is present, as
// @foxglove/schemas' JSON schemas require (checked by tests/mcap/js/read_mcap.mjs).
#pragma once

#include <cstdint>
#include <string>

#include "core/se2.h"
#include "runtime/ros2_messages.h"

namespace v2v::runtime {

// foxglove.SceneUpdate: one entity `entity_id` (replacing the previous one of that id).
std::string SceneUpdateJson(const ros2::PredictedObjects& objects, const std::string& entity_id);
// foxglove.FrameTransform: `child` in `parent` at stamp_ns.
std::string FrameTransformJson(int64_t stamp_ns, const std::string& parent, const std::string& child, const Se2& pose);

// The JSON schemas written into a recording for these channels (the name is what Foxglove
// matches; the schema states the fields these messages carry).
extern const char* const kSceneUpdateSchema;
extern const char* const kFrameTransformSchema;

}  // namespace v2v::runtime
