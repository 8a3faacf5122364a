#include "vehicle/node_settings.h"

#include <algorithm>
#include <cstring>
#include <sstream>

#include "vehicle/node_spec.h"

namespace v2v::vehicle {

NodeSetting::NodeSetting(const char* key_in, const char* flag_in, std::string help_in, Field field_in)
    : key(key_in), flag(flag_in), help(std::move(help_in)), field(field_in) {}

NodeSetting& NodeSetting::Range(double lo_in, double hi_in) {
  values = Values::kRange;
  lo = lo_in;
  hi = hi_in;
  return *this;
}

NodeSetting& NodeSetting::OneOf(std::vector<std::string> v) {
  values = Values::kOneOf;
  one_of = std::move(v);
  return *this;
}

NodeSetting& NodeSetting::Ros2Topic() {
  values = Values::kRos2Topic;
  return *this;
}

NodeSetting& NodeSetting::Unset(double value) {
  has_unset = true;
  unset = value;
  return *this;
}

NodeSetting& NodeSetting::EmptyIsNone() {
  has_unset = true;
  return *this;
}

NodeSetting& NodeSetting::Exists(Path kind) {
  path = kind;
  return *this;
}

namespace {

// The field as a number (false for strings, flags and lists).
bool NumberOf(const NodeSetting::Field& f, double* out) {
  return std::visit(
      [out](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
          *out = static_cast<double>(*p);
          return true;
        }
        return false;
      },
      f);
}

}  // namespace

bool NodeSetting::IsUnset() const {
  if (!has_unset) return false;
  if (auto* s = std::get_if<std::string*>(&field)) return (*s)->empty();
  double v = 0;
  return NumberOf(field, &v) && v == unset;
}

std::string NodeSetting::Error(const std::string& prefix) const {
  if (IsUnset()) return "";
  const std::string name = prefix + key;
  double v = 0;
  switch (values) {
    case Values::kAny:
      return "";
    case Values::kRange: {
      if (!NumberOf(field, &v) || (v >= lo && v <= hi)) return "";
      std::ostringstream s;
      s << name << " must be in [" << lo << ", " << hi << "], got " << v;
      return s.str();
    }
    case Values::kOneOf: {
      const std::string& value = *std::get<std::string*>(field);
      if (std::find(one_of.begin(), one_of.end(), value) != one_of.end()) return "";
      std::string list;
      for (const std::string& o : one_of) list += (list.empty() ? "" : ", ") + o;
      return name + " must be one of " + list + ", got '" + value + "'";
    }
    case Values::kRos2Topic: {
      const std::string e = Ros2TopicNameError(*std::get<std::string*>(field));
      return e.empty() ? "" : name + ": " + e;
    }
  }
  return "";
}

std::vector<NodeSetting> MethodSettings(aggregation::MethodOptions& o) {
  return {
      NodeSetting("backbone_weights", "--backbone", "the single-vehicle network (model.pt) of No Fusion, Output Fusion and the senders' z",
                  &o.backbone_weights),
      NodeSetting("v2vnet_backbone_weights", "--v2vnet-backbone",
                  "the frozen backbone of a V2VNet model without its own (the v2vnet stage's --backbone)", &o.v2vnet_backbone_weights),
      NodeSetting("fusion_weights", "--fusion-weights", "V2VNet model.pt (aggregation + output network)", &o.fusion_weights),
      NodeSetting("codec_weights", "--codec-weights", "the learned feature codec (model.pt)", &o.codec_weights),
      NodeSetting("lidar_weights", "--lidar-weights",
                  "LiDAR Fusion's detector (`v2v train --stage lidar`; empty: the single-vehicle network)", &o.lidar_weights),
      NodeSetting("draco_bits", "--draco-bits", "LiDAR Fusion: Draco position bits", &o.draco_bits).Range(1, 30),
      NodeSetting("output_min_score", "--output-min-score", "Output Fusion: the lowest score a vehicle sends", &o.output_min_score)
          .Range(0, 0.99),
      NodeSetting("output_nms_iou", "--output-nms-iou", "Output Fusion: the receiver's NMS IoU over its own and the received boxes",
                  &o.output_nms_iou)
          .Range(0.01, 0.99),
      NodeSetting("z_channels", nullptr, "channels of z (the shipped networks': 64)", &o.z_channels).Range(1, 1024),
  };
}

std::vector<NodeSetting> PipelineSettings(PipelineSpec& p) {
  std::vector<std::string> methods = aggregation::MethodNames();
  methods.insert(methods.begin(), "synthetic");
  std::vector<NodeSetting> s = {
      NodeSetting("method", "--method",
                  "what the vehicles send and fuse: " + aggregation::MethodNameList() +
                      ", or synthetic (fixed-size random frames, no perception; transport tests)",
                  &p.method)
          .OneOf(methods),
      NodeSetting("sync_triggers", "--sync-triggers",
                  "every SDV sweeps at the frame time (sim.sdv.max_trigger_offset_s = 0), as `v2v eval` assumes", &p.sync_triggers),
      NodeSetting("threads", nullptr, "libtorch threads of the node's process", &p.options.threads).Range(1, 64),
  };
  for (NodeSetting& m : MethodSettings(p.options)) s.push_back(std::move(m));
  return s;
}

std::vector<NodeSetting> LinkSettings(LinkSpec& l) {
  return {
      NodeSetting("link", "--link", "ideal, radio or trace", &l.link).OneOf({"ideal", "radio", "trace"}),
      NodeSetting("rate_scale", "--rate-scale", "multiplies the radio rate table", &l.rate_scale).Range(1e-6, 1e6),
      NodeSetting("rate_mbps", "--rate-mbps", "flat radio rate instead of the distance table", &l.rate_mbps).Range(1e-6, 1e6).Unset(0),
      NodeSetting("range_m", "--range", "broadcast range, m (default 70)", &l.range_m).Range(1, 2000).Unset(0),
      NodeSetting("fragment_loss", "--fragment-loss", "flat loss rate per 1400-byte fragment, 0..1 (default: by distance)",
                  &l.fragment_loss)
          .Range(0, 1)
          .Unset(-1),
      NodeSetting("jitter_ms", "--jitter-ms", "access-latency jitter sigma, ms (default 0.5)", &l.jitter_ms).Range(0, 1000).Unset(-1),
      NodeSetting("window_ms", "--window-ms", "fusion deadline after the receiver's sweep start, ms", &l.window_ms).Range(100, 1000),
  };
}

std::vector<NodeSetting> TopLevelSettings(NodeSpec& s) {
  return {
      NodeSetting("config", nullptr, "experiment config file (empty: the built-in defaults; the CLI's --config)", &s.config),
      NodeSetting("seed", "--seed", "scenario (V2V-Sim snippet seed)", &s.seed),
      NodeSetting("id", "--id", "this vehicle's actor id (required without --spec)", &s.id),
      NodeSetting("fleet", "--fleet", "comma-separated ids of all SDVs (known senders)", &s.fleet),
      NodeSetting("first_frame", "--first-frame", "first frame", &s.first_frame).Range(0, 1e9),
      // 0 (until stopped) only with --sensor dds: ValidateNodeSpec.
      NodeSetting("frames", "--frames", "number of sweeps (--sensor dds: end after this many; default: at SIGTERM)", &s.frames)
          .Range(0, 1e9),
      NodeSetting("epoch_ns", "--epoch-ns", "unix ns of sim time 0 (default: now + 1 s)", &s.epoch_ns).Unset(0),
      NodeSetting("time_scale", "--time-scale", "sim seconds per wall second", &s.time_scale).Range(0.01, 100),
      NodeSetting("dds", "--dds", "cyclone or fastdds", &s.dds).OneOf({"cyclone", "fastdds"}),
      NodeSetting("domain", "--domain", "DDS domain id", &s.domain).Range(0, 230),
      NodeSetting("dds_config", "--dds-config", "vendor XML (default: the built-in loopback config, deploy/dds/)", &s.dds_config)
          .Exists(NodeSetting::Path::kExistingFile),
      NodeSetting("payload_bytes", "--payload-bytes", "frame size of --method synthetic", &s.payload_bytes).Range(1, 4 << 20),
      NodeSetting("metrics", "--metrics", "JSON-lines metrics file", &s.metrics),
      NodeSetting("topic_suffix", "--topic-suffix", "appended to topic names (isolates runs)", &s.topic_suffix),
      NodeSetting("writer_registry", "--writer-registry",
                  "a directory the fleet's nodes share: name this node's DDS writers there and accept each --fleet id only from the "
                  "writers its file names (`v2v fleet` passes OUT/writers; default: ids bind to the first writer accepted)",
                  &s.writer_registry),
      NodeSetting("secure", "--secure",
                  "DDS Security with identity vehicle_<id> from this fleet PKI directory (deploy/security/make_fleet_pki.sh); "
                  "docs/security.md",
                  &s.secure)
          .Exists(NodeSetting::Path::kExistingDirectory),
      NodeSetting("ros2_objects", "--ros2-objects",
                  "also publish the fused objects as Autoware PredictedObjects on this ROS 2 topic (e.g. "
                  "/perception/object_recognition/objects; DDS topic rt/...); docs/integration.md",
                  &s.ros2_objects)
          .Ros2Topic()
          .EmptyIsNone(),
      NodeSetting("ros2_min_score", "--ros2-min-score", "leave boxes scored below this out of --ros2-objects (0: every box, as on v2v_detections)",
                  &s.ros2_min_score)
          .Range(0, 1),
      NodeSetting("sensor", "--sensor",
                  "where the vehicle senses: sim (V2V-Sim), dds (ROS 2 PointCloud2 + Odometry of a vehicle stack; wall clock) or "
                  "recording (--recording)",
                  &s.sensor)
          .OneOf({"sim", "dds", "recording"}),
      NodeSetting("recording", "--recording",
                  "sweep recording to replay (`v2v sim record-sweeps`, `--record-sweeps`); its first sweep starts 1 s from now unless "
                  "--epoch-ns",
                  &s.recording)
          .Exists(NodeSetting::Path::kExistingDirectory),
      NodeSetting("record_sweeps", "--record-sweeps",
                  "also write the sweeps the node senses (any --sensor) as a sweep recording into this new directory, for `--sensor "
                  "recording` (~2 MB per sweep)",
                  &s.record_sweeps),
      NodeSetting("mcap", "--mcap",
                  "record the run as an MCAP file Foxglove opens (per sweep: status, fused objects, transform; docs/recording.md)", &s.mcap),
      NodeSetting("cloud_topic", "--cloud-topic", "--sensor dds: the LiDAR's sensor_msgs/PointCloud2 ROS 2 topic", &s.cloud_topic)
          .Ros2Topic(),
      NodeSetting("odometry_topic", "--odometry-topic", "--sensor dds: the localiser's nav_msgs/Odometry ROS 2 topic", &s.odometry_topic)
          .Ros2Topic(),
      // The CLI's --footprint LxW sets both.
      NodeSetting("footprint_length_m", nullptr, "--sensor dds: the vehicle's own box length, m (its fusion ignores it)",
                  &s.footprint_length_m)
          .Range(0.1, 100),
      NodeSetting("footprint_width_m", nullptr, "--sensor dds: the vehicle's own box width, m", &s.footprint_width_m).Range(0.1, 100),
      NodeSetting("sensor_period_ms", "--sensor-period-ms", "--sensor dds: the LiDAR's sweep period", &s.sensor_period_ms).Range(10, 1000),
  };
}

namespace {

bool Listed(const char* key, std::initializer_list<const char*> keys) {
  return std::any_of(keys.begin(), keys.end(), [key](const char* k) { return std::strcmp(k, key) == 0; });
}

}  // namespace

std::vector<NodeSetting> OnlySettings(std::vector<NodeSetting> all, std::initializer_list<const char*> keys) {
  all.erase(std::remove_if(all.begin(), all.end(), [&](const NodeSetting& s) { return !Listed(s.key, keys); }), all.end());
  return all;
}

std::vector<NodeSetting> WithoutSettings(std::vector<NodeSetting> all, std::initializer_list<const char*> keys) {
  all.erase(std::remove_if(all.begin(), all.end(), [&](const NodeSetting& s) { return Listed(s.key, keys); }), all.end());
  return all;
}

}  // namespace v2v::vehicle
