// One vehicle's run as an MCAP file (mcap/mcap_writer.h) that Foxglove opens: at each sweep's
// deadline the node records, under /vehicle_<id>/,
//   status   json, v2v.SweepStatus: the sweep's metrics line (frame, senders fused, their Δt,
//            lateness, detections, bytes sent; docs/runtime.md);
//   objects  json, foxglove.SceneUpdate: the fused objects in the map frame (cubes coloured by
//            score, 3 s forecasts as lines; runtime/record/foxglove_scene.h);
//   tf       json, foxglove.FrameTransform: map -> vehicle_<id> at the sweep start;
//   detections  json, v2v.DetectionFrame: the fused frame exactly as published (receiver
//            frame; runtime/record/detection_json.h), what `v2v score --mcap` rescores;
//   points   json, foxglove.PointCloud: the vehicle's sweep (downsampled), in vehicle_<id>,
//            where the processor exposes it (SweepProcessor::SensedPoints);
//   ground_truth  json, foxglove.SceneUpdate: the scored objects (green) and the other SDVs
//            (cyan) in vehicle_<id>, where the caller knows them (a simulated sensor);
//   dds/sent/<topic>, dds/received/<topic>  cdr, omgidl schema of its v2v type (the IDL text):
//            every DDS sample the node wrote or took on a v2v topic (its own echoes left out),
//            byte for byte what DDS carries (runtime/transport/cdr.h); channel metadata
//            dds_topic, direction, vehicle; what `v2v replay` republishes;
// and once, at the start, /run (json, v2v.Run): what the caller says the run is (the scenario,
// the fleet, the frames; `v2v node` writes its options),
// with log time = the node's clock when it recorded (sim time in emulation; ns, clamped at 0)
// and publish time = the sweep start. A node stopped mid-run leaves the whole chunks written
// so far (a reader reports the cut). Not thread-safe: the node's loop only.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/se2.h"
#include "core/status.h"
#include "runtime/messages.h"
#include "runtime/record/foxglove_scene.h"
#include "runtime/ros2_messages.h"

namespace v2v::mcap {
class McapWriter;
}

namespace v2v::runtime {

class NodeRecorder {
 public:
  // `run_json`: a JSON object describing the run (recorded on /run).
  static StatusOr<std::unique_ptr<NodeRecorder>> Open(const std::string& path, uint32_t vehicle_id, const std::string& run_json);
  ~NodeRecorder();

  // `fused`: the sweep's DetectionFrame as published; `objects`: the same as PredictedObjects
  // (map frame); `status_json`: its metrics line.
  Status Sweep(int64_t log_time_ns, const DetectionFrame& fused, const Se2& pose, const ros2::PredictedObjects& objects,
               const std::string& status_json);
  // The sweep's points (at most max_points kept) and its ground truth, both in vehicle_<id>.
  Status Points(int64_t log_time_ns, int64_t sweep_start_ns, const std::vector<SensorPoint>& points, size_t max_points);
  Status GroundTruth(int64_t log_time_ns, int64_t sweep_start_ns, const std::vector<GroundTruthBox>& boxes);
  // A DDS sample written (`sent`) or taken on DDS topic `dds_topic`; v2v kinds only.
  Status Sample(bool sent, const std::string& dds_topic, int64_t log_time_ns, const AnyMessage& message);
  Status Close();

 private:
  NodeRecorder() = default;
  std::unique_ptr<mcap::McapWriter> writer_;
  uint32_t id_ = 0;
  uint16_t status_ = 0, objects_ = 0, tf_ = 0, detections_ = 0;
  uint16_t scene_schema_ = 0;
  std::optional<uint16_t> points_, truth_;  // added with the first of each
  uint32_t points_sequence_ = 0, truth_sequence_ = 0;
  uint32_t sequence_ = 0;
  std::map<TopicKind, uint16_t> cdr_schemas_;
  struct SampleChannel {
    uint16_t id = 0;
    uint32_t sequence = 0;
  };
  std::map<std::pair<bool, std::string>, SampleChannel> sample_channels_;
};

}  // namespace v2v::runtime
