#include "vehicle/node_settings.h"

#include "aggregation/method_settings.h"
#include "vehicle/node_spec.h"

namespace v2v::vehicle {

std::vector<Setting> PipelineSettings(PipelineSpec& p) {
  std::vector<std::string> methods = aggregation::MethodNames();
  methods.insert(methods.begin(), "synthetic");
  std::vector<Setting> s = {
      Setting("method", "--method",
              "what the vehicles send and fuse: " + aggregation::MethodNameList() +
                  ", or synthetic (fixed-size random frames, no perception; transport tests)",
              &p.method)
          .OneOf(methods),
      Setting("sync_triggers", "--sync-triggers",
              "every SDV sweeps at the frame time (sim.sdv.max_trigger_offset_s = 0), as `v2v eval` assumes", &p.sync_triggers),
      Setting("threads", nullptr, "libtorch threads of the node's process", &p.options.threads).Range(1, 64),
  };
  for (Setting& m : aggregation::MethodSettings(p.options)) s.push_back(std::move(m));
  return s;
}

std::vector<Setting> LinkSettings(LinkSpec& l) {
  return {
      Setting("link", "--link", "ideal, radio or trace", &l.link).OneOf({"ideal", "radio", "trace"}),
      Setting("rate_scale", "--rate-scale", "multiplies the radio rate table", &l.rate_scale).Range(1e-6, 1e6),
      Setting("rate_mbps", "--rate-mbps", "flat radio rate instead of the distance table", &l.rate_mbps).Range(1e-6, 1e6).Unset(0),
      Setting("range_m", "--range", "broadcast range, m (default 70)", &l.range_m).Range(1, 2000).Unset(0),
      Setting("fragment_loss", "--fragment-loss", "flat loss rate per 1400-byte fragment, 0..1 (default: by distance)",
              &l.fragment_loss)
          .Range(0, 1)
          .Unset(-1),
      Setting("jitter_ms", "--jitter-ms", "access-latency jitter sigma, ms (default 0.5)", &l.jitter_ms).Range(0, 1000).Unset(-1),
      Setting("window_ms", "--window-ms", "fusion deadline after the receiver's sweep start, ms (default 1.5 sweep periods: a node's publish and fusion fall due half a period apart; a slow link wants more)", &l.window_ms).Range(100, 1000),
  };
}

std::vector<Setting> TopLevelSettings(NodeSpec& s) {
  return {
      Setting("config", nullptr, "experiment config file (empty: the built-in defaults; the CLI's --config)", &s.config),
      Setting("seed", "--seed", "scenario (V2V-Sim snippet seed)", &s.seed),
      Setting("id", "--id", "this vehicle's actor id (required without --spec)", &s.id),
      Setting("fleet", "--fleet", "comma-separated ids of all SDVs (known senders)", &s.fleet),
      Setting("first_frame", "--first-frame", "first frame", &s.first_frame).Range(0, 1e9),
      // 0 (until stopped) only with --sensor dds: ValidateNodeSpec.
      Setting("frames", "--frames", "number of sweeps (--sensor dds: end after this many; default: at SIGTERM)", &s.frames)
          .Range(0, 1e9),
      Setting("epoch_ns", "--epoch-ns", "unix ns of sim time 0 (default: now + 1 s)", &s.epoch_ns).Unset(0),
      Setting("time_scale", "--time-scale", "sim seconds per wall second", &s.time_scale).Range(0.01, 100),
      Setting("dds", "--dds", "cyclone or fastdds", &s.dds).OneOf({"cyclone", "fastdds"}),
      Setting("domain", "--domain", "DDS domain id", &s.domain).Range(0, 230),
      Setting("dds_config", "--dds-config", "vendor XML (default: the built-in loopback config, deploy/dds/)", &s.dds_config)
          .Exists(Setting::Path::kExistingFile),
      Setting("payload_bytes", "--payload-bytes", "frame size of --method synthetic", &s.payload_bytes).Range(1, 4 << 20),
      Setting("metrics", "--metrics", "JSON-lines metrics file", &s.metrics),
      Setting("topic_suffix", "--topic-suffix", "appended to topic names (isolates runs)", &s.topic_suffix),
      Setting("writer_registry", "--writer-registry",
              "a directory the fleet's nodes share: name this node's DDS writers there and accept each --fleet id only from the "
              "writers its file names (`v2v fleet` passes OUT/writers; default: ids bind to the first writer accepted)",
              &s.writer_registry),
      Setting("secure", "--secure",
              "DDS Security with identity vehicle_<id> from this fleet PKI directory (deploy/security/make_fleet_pki.sh); "
              "docs/security.md",
              &s.secure)
          .Exists(Setting::Path::kExistingDirectory),
      Setting("ros2_objects", "--ros2-objects",
              "also publish the fused objects as Autoware PredictedObjects on this ROS 2 topic (e.g. "
              "/perception/object_recognition/objects; DDS topic rt/...); docs/integration.md",
              &s.ros2_objects)
          .Checked(Ros2TopicNameError)
          .EmptyIsNone(),
      Setting("ros2_min_score", "--ros2-min-score", "leave boxes scored below this out of --ros2-objects (0: every box, as on v2v_detections)",
              &s.ros2_min_score)
          .Range(0, 1),
      Setting("sensor", "--sensor",
              "where the vehicle senses: sim (V2V-Sim), dds (ROS 2 PointCloud2 + Odometry of a vehicle stack; wall clock) or "
              "recording (--recording)",
              &s.sensor)
          .OneOf({"sim", "dds", "recording"}),
      Setting("recording", "--recording",
              "sweep recording to replay (`v2v sim record-sweeps`, `--record-sweeps`); its first sweep starts 1 s from now unless "
              "--epoch-ns",
              &s.recording)
          .Exists(Setting::Path::kExistingDirectory),
      Setting("prerender", "--prerender",
              "--sensor sim: ray-cast every sweep before the epoch, so the emulator's sensing stays out of the vehicle's "
              "sweeps (~2 MB of memory per sweep; runs longer than " +
                  std::to_string(kMaxPrerenderedSweeps) + " sweeps cast live)",
              &s.prerender),
      Setting("record_sweeps", "--record-sweeps",
              "also write the sweeps the node senses (any --sensor) as a sweep recording into this new directory, for `--sensor "
              "recording` (~2 MB per sweep)",
              &s.record_sweeps),
      Setting("mcap", "--mcap",
              "record the run as an MCAP file Foxglove opens (per sweep: status, fused objects, transform; docs/recording.md)", &s.mcap),
      Setting("cloud_topic", "--cloud-topic", "--sensor dds: the LiDAR's sensor_msgs/PointCloud2 ROS 2 topic", &s.cloud_topic)
          .Checked(Ros2TopicNameError),
      Setting("odometry_topic", "--odometry-topic", "--sensor dds: the localiser's nav_msgs/Odometry ROS 2 topic", &s.odometry_topic)
          .Checked(Ros2TopicNameError),
      // The CLI's --footprint LxW sets both.
      Setting("footprint_length_m", nullptr, "--sensor dds: the vehicle's own box length, m (its fusion ignores it)",
              &s.footprint_length_m)
          .Range(0.1, 100),
      Setting("footprint_width_m", nullptr, "--sensor dds: the vehicle's own box width, m", &s.footprint_width_m).Range(0.1, 100),
      Setting("sensor_period_ms", "--sensor-period-ms", "--sensor dds: the LiDAR's sweep period", &s.sensor_period_ms).Range(10, 1000),
  };
}

}  // namespace v2v::vehicle
