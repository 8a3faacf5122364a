// A fused DetectionFrame as JSON (the `v2v.DetectionFrame` channel of a node's recording,
// runtime/record/node_recorder.h), exactly: every float and double is written with the digits
// that read back to the same value, so `v2v score --mcap` rescores the very frames the node
// published. Reading validates: a field missing or of the wrong type, a non-finite number, more
// boxes than a node accepts (ValidationLimits::max_detections) are errors, not crashes.
#pragma once

#include <string>

#include "core/status.h"
#include "runtime/messages.h"

namespace v2v::runtime {

std::string DetectionFrameToJson(const DetectionFrame& frame);
StatusOr<DetectionFrame> DetectionFrameFromJson(const std::string& json);

// The JSON schema written for the channel.
extern const char* const kDetectionFrameSchema;

}  // namespace v2v::runtime
