// A fleet run read back from its vehicles' MCAP recordings (runtime/record/node_recorder.h):
// the scenario it ran (the /run message every node wrote: seed, fleet, frames, config) and each
// vehicle's fused DetectionFrames exactly as published — what `v2v score --mcap` scores with
// the fleet's own scorer (vehicle/fleet_scorer.h), so the offline score equals the online one.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/status.h"
#include "runtime/messages.h"
#include "vehicle/fleet_scorer.h"

namespace v2v::vehicle {

struct RecordedRun {
  uint64_t seed = 0;
  std::vector<uint32_t> fleet;
  int first_frame = 0, num_frames = 0;
  std::string config_path;    // the nodes' --config ("" : built-in defaults)
  bool sync_triggers = false;
  std::map<FrameKey, runtime::DetectionFrame> frames;  // (vehicle, frame) -> fused frame; the first of repeats
  std::vector<std::string> warnings;  // a cut file (a node killed mid-run): its whole chunks are used
};

// Errors: a file unreadable or corrupt (CRC, structure), no /run message, files of different
// runs, a detections message that does not parse. A truncated file is a warning, not an error.
StatusOr<RecordedRun> ReadRecordedRun(const std::vector<std::string>& mcap_files);

}  // namespace v2v::vehicle
