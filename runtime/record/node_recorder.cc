#include "runtime/record/node_recorder.h"

#include <algorithm>

#include "mcap/mcap_writer.h"
#include "runtime/record/detection_json.h"
#include "runtime/record/foxglove_scene.h"
#include "runtime/transport/cdr.h"

namespace v2v::runtime {
namespace {

constexpr const char* kStatusSchema =
    R"json({"title":"v2v.SweepStatus","description":"one sweep of a v2v node (docs/runtime.md)","type":"object",)json"
    R"json("properties":{"frame":{"type":"integer"},"t_ns":{"type":"integer"},"fused":{"type":"integer"},)json"
    R"json("senders":{"type":"array"},"delta_t_ms":{"type":"array"},"lateness_ms":{"type":"number"},)json"
    R"json("detections":{"type":"integer"},"sent_bytes":{"type":"integer"},)json"
    R"json("rejected":{"type":"object","description":"samples rejected since the last sweep, by reason"},)json"
    R"json("link_drops":{"type":"object","description":"frames the link model dropped since the last sweep, by reason"}}})json";

constexpr const char* kRunSchema =
    R"json({"title":"v2v.Run","description":"what the run was: scenario seed, fleet, frames, method, config",)json"
    R"json("type":"object"})json";

// MCAP times are unsigned: a clock before its epoch records as 0.
uint64_t McapTime(int64_t ns) { return static_cast<uint64_t>(std::max<int64_t>(ns, 0)); }

}  // namespace

NodeRecorder::~NodeRecorder() = default;

StatusOr<std::unique_ptr<NodeRecorder>> NodeRecorder::Open(const std::string& path, uint32_t vehicle_id, const std::string& run_json) {
  std::unique_ptr<NodeRecorder> r(new NodeRecorder());
  r->id_ = vehicle_id;
  mcap::WriterOptions o;
  o.library = "v2v node";
  o.chunk_bytes = 256 << 10;  // ~1 s of sweeps: what a node killed mid-run can lose
  V2V_ASSIGN_OR_RETURN(r->writer_, mcap::McapWriter::Open(path, o));
  const std::string ns = "/vehicle_" + std::to_string(vehicle_id) + "/";
  V2V_ASSIGN_OR_RETURN(const uint16_t status, r->writer_->AddSchema("v2v.SweepStatus", "jsonschema", kStatusSchema));
  V2V_ASSIGN_OR_RETURN(const uint16_t scene, r->writer_->AddSchema("foxglove.SceneUpdate", "jsonschema", kSceneUpdateSchema));
  V2V_ASSIGN_OR_RETURN(const uint16_t tf, r->writer_->AddSchema("foxglove.FrameTransform", "jsonschema", kFrameTransformSchema));
  V2V_ASSIGN_OR_RETURN(r->status_, r->writer_->AddChannel(status, ns + "status", "json"));
  V2V_ASSIGN_OR_RETURN(r->objects_, r->writer_->AddChannel(scene, ns + "objects", "json"));
  r->scene_schema_ = scene;
  V2V_ASSIGN_OR_RETURN(r->tf_, r->writer_->AddChannel(tf, ns + "tf", "json"));
  V2V_ASSIGN_OR_RETURN(const uint16_t det, r->writer_->AddSchema("v2v.DetectionFrame", "jsonschema", kDetectionFrameSchema));
  V2V_ASSIGN_OR_RETURN(r->detections_, r->writer_->AddChannel(det, ns + "detections", "json"));
  V2V_ASSIGN_OR_RETURN(const uint16_t run_schema, r->writer_->AddSchema("v2v.Run", "jsonschema", kRunSchema));
  V2V_ASSIGN_OR_RETURN(const uint16_t run, r->writer_->AddChannel(run_schema, "/run", "json"));
  V2V_RETURN_IF_ERROR(r->writer_->Write(run, 0, 0, 0, run_json.data(), run_json.size()));
  V2V_RETURN_IF_ERROR(r->writer_->Flush());  // the run's description is on disk before any sweep
  return r;
}

Status NodeRecorder::Sweep(int64_t log_time_ns, const DetectionFrame& fused, const Se2& pose, const ros2::PredictedObjects& objects,
                           const std::string& status_json) {
  const int64_t sweep_start_ns = fused.header.sweep_start_ns;
  const uint64_t log = McapTime(log_time_ns);
  const uint64_t pub = McapTime(sweep_start_ns);
  const std::string scene = SceneUpdateJson(objects, "vehicle_" + std::to_string(id_) + "/fused");
  const std::string tf = FrameTransformJson(sweep_start_ns, "map", "vehicle_" + std::to_string(id_), pose);
  V2V_RETURN_IF_ERROR(writer_->Write(tf_, sequence_, log, pub, tf.data(), tf.size()));
  V2V_RETURN_IF_ERROR(writer_->Write(objects_, sequence_, log, pub, scene.data(), scene.size()));
  V2V_RETURN_IF_ERROR(writer_->Write(status_, sequence_, log, pub, status_json.data(), status_json.size()));
  const std::string det = DetectionFrameToJson(fused);
  V2V_RETURN_IF_ERROR(writer_->Write(detections_, sequence_, log, pub, det.data(), det.size()));
  ++sequence_;
  return Status::Ok();
}

Status NodeRecorder::Points(int64_t log_time_ns, int64_t sweep_start_ns, const std::vector<SensorPoint>& points,
                            size_t max_points) {
  const std::string frame = "vehicle_" + std::to_string(id_);
  if (!points_) {
    V2V_ASSIGN_OR_RETURN(const uint16_t schema, writer_->AddSchema("foxglove.PointCloud", "jsonschema", kPointCloudSchema));
    V2V_ASSIGN_OR_RETURN(points_, writer_->AddChannel(schema, "/" + frame + "/points", "json"));
  }
  const std::string cloud = PointCloudJson(sweep_start_ns, frame, points, max_points);
  const uint64_t log = McapTime(log_time_ns);
  const uint64_t pub = McapTime(sweep_start_ns);
  return writer_->Write(*points_, points_sequence_++, log, pub, cloud.data(), cloud.size());
}

Status NodeRecorder::GroundTruth(int64_t log_time_ns, int64_t sweep_start_ns, const std::vector<GroundTruthBox>& boxes) {
  const std::string frame = "vehicle_" + std::to_string(id_);
  if (!truth_) {
    V2V_ASSIGN_OR_RETURN(truth_, writer_->AddChannel(scene_schema_, "/" + frame + "/ground_truth", "json"));
  }
  const std::string scene = GroundTruthSceneJson(sweep_start_ns, frame, boxes, frame + "/ground_truth");
  const uint64_t log = McapTime(log_time_ns);
  const uint64_t pub = McapTime(sweep_start_ns);
  return writer_->Write(*truth_, truth_sequence_++, log, pub, scene.data(), scene.size());
}

Status NodeRecorder::Sample(bool sent, const std::string& dds_topic, int64_t log_time_ns, const AnyMessage& m) {
  const TopicKind kind = KindOf(m);
  if (!HasV2vCdr(kind)) return InvalidArgumentError("record: only v2v kinds are recorded as CDR");
  auto schema = cdr_schemas_.find(kind);
  if (schema == cdr_schemas_.end()) {
    V2V_ASSIGN_OR_RETURN(const uint16_t sid, writer_->AddSchema(V2vIdlTypeName(kind), "omgidl", V2vMessagesIdl()));
    schema = cdr_schemas_.emplace(kind, sid).first;
  }
  auto channel = sample_channels_.find({sent, dds_topic});
  if (channel == sample_channels_.end()) {
    const std::string direction = sent ? "sent" : "received";
    const std::string topic = "/vehicle_" + std::to_string(id_) + "/dds/" + direction + "/" + dds_topic;
    SampleChannel c;
    V2V_ASSIGN_OR_RETURN(c.id, writer_->AddChannel(schema->second, topic, "cdr",
                                                   {{"dds_topic", dds_topic}, {"direction", direction},
                                                    {"vehicle", std::to_string(id_)}}));
    channel = sample_channels_.emplace(std::make_pair(sent, dds_topic), c).first;
  }
  V2V_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, EncodeCdr(m));
  const uint64_t log = McapTime(log_time_ns);
  V2V_RETURN_IF_ERROR(writer_->Write(channel->second.id, channel->second.sequence++, log, log, bytes.data(), bytes.size()));
  return Status::Ok();
}

Status NodeRecorder::Close() { return writer_->Close(); }

}  // namespace v2v::runtime
