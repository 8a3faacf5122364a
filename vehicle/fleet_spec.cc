#include "vehicle/fleet_spec.h"

#include "core/atomic_file.h"
#include "core/setting_json.h"
#include "vehicle/node_settings.h"

namespace v2v::vehicle {

std::vector<Setting> FleetSettings(FleetSpec& f) {
  using Path = Setting::Path;
  return {
      Setting("config", nullptr, "experiment config file (empty: the built-in defaults; the CLI's --config)", &f.config),
      Setting("seed", "--seed", "scenario (V2V-Sim snippet seed)", &f.seed),
      Setting("sdvs", "--sdvs", "SDVs per fleet (the recording vehicle + its nearest candidates)", &f.sdvs).Range(1, 64),
      Setting("first_frame", "--first-frame", "first frame", &f.first_frame).Range(0, 1e9),
      Setting("frames", "--frames", "sweeps per vehicle", &f.frames).Range(1, 1e9),
      Setting("time_scale", "--time-scale", "sim seconds per wall second", &f.time_scale).Range(0.01, 100),
      Setting("dds", "--dds", "cyclone, fastdds or mixed", &f.dds).OneOf({"cyclone", "fastdds", "mixed"}),
      Setting("out", "--out", "output directory (metrics, logs, fleet.json, report.json)", &f.out),
      Setting("topic_suffix", "--topic-suffix", "appended to topic names (isolates concurrent fleets)", &f.topic_suffix),
      Setting("verify", "--verify",
              "after the run, recompute every vehicle's frames offline and require identical bitstreams and detections (needs "
              "--link ideal --sync-triggers; every method)",
              &f.verify),
      Setting("score", "!--no-score", "do not score the detections online", &f.score),
      Setting("prerender", "--prerender",
              "every node ray-casts its sweeps before the epoch (the emulator's sensing out of the vehicles' sweeps; "
              "docs/bench/vehicle.md: it did not make the main job's deadlines)",
              &f.prerender),
      Setting("startup_s", "--startup",
              "wall seconds for processes to load and discover (default: 3 for synthetic, 5 + 1.5 per SDV otherwise, + 5 ms per "
              "pre-rendered sweep of the fleet)",
              &f.startup_s)
          .Range(0.5, 120)
          .Unset(0),
      Setting("payload_bytes", "--payload-bytes", "frame size of --method synthetic", &f.payload_bytes).Range(1, 4 << 20),
      Setting("stalls", "--stall", "fault injection: SIGSTOP SDV INDEX at AT seconds, SIGCONT after FOR seconds (INDEX:AT:FOR, repeatable)",
              &f.stalls),
      Setting("skews", "--skew", "fault injection: SDV INDEX's clock runs MS sim milliseconds ahead (> 0) or behind (INDEX:MS, repeatable)",
              &f.skews),
      Setting("kills", "--kill", "fault injection: SIGKILL SDV INDEX after SECONDS (INDEX:SECONDS, repeatable)", &f.kills),
      Setting("record_dir", "--record",
              "each vehicle records its run as DIR/vehicle_<id>.mcap (status, fused objects, transforms; Foxglove opens it: "
              "docs/recording.md)",
              &f.record_dir),
      Setting("ros2_objects", "--ros2-objects",
              "each vehicle also publishes Autoware PredictedObjects on /v2v<suffix>/vehicle_<id>/perception/object_recognition/objects "
              "(docs/integration.md)",
              &f.ros2_objects),
      Setting("netns_prefix", "--netns-prefix", "run node i in network namespace PREFIXi (see deploy/netns/fleet_netns.sh)", &f.netns_prefix),
      Setting("dds_config", "--dds-config", "vendor XML for every node (with --netns-prefix: the generated one)", &f.dds_config)
          .Exists(Path::kExistingFile),
      Setting("secure_pki", "--secure",
              "DDS Security (authenticated, access-controlled, encrypted) with the fleet PKI in this directory; made with "
              "deploy/security/make_fleet_pki.sh if missing; docs/security.md",
              &f.secure_pki),
  };
}

namespace {

std::vector<SettingGroup> Groups(FleetSpec& f) {
  return {{"", FleetSettings(f)}, {"pipeline", PipelineSettings(f.pipeline)}, {"link", LinkSettings(f.link)}};
}

}  // namespace

Status ValidateFleetSpec(const FleetSpec& spec) {
  FleetSpec f = spec;  // the settings bind mutable fields
  if (const std::string e = FirstSettingError(Groups(f)); !e.empty()) return InvalidArgumentError("fleet spec: " + e);
  if (!f.secure_pki.empty() && f.ros2_objects)
    return InvalidArgumentError("--ros2-objects and --secure: the fleet permissions grant the v2v topics only, not rt/ topics (docs/security.md)");
  if (!f.secure_pki.empty() && f.dds == "mixed")
    return InvalidArgumentError("--secure needs one vendor: Cyclone DDS 0.10 and Fast DDS 2.9 do not complete each other's "
                                "secure handshake (docs/security.md)");
  return Status::Ok();
}

std::string FleetSpecToJson(const FleetSpec& spec) {
  FleetSpec f = spec;
  return SettingGroupsToJson(Groups(f)).dump(1);
}

StatusOr<FleetSpec> FleetSpecFromJson(const std::string& text) {
  FleetSpec f;
  V2V_RETURN_IF_ERROR(ReadSettingGroups(text, "fleet spec", Groups(f)));
  V2V_RETURN_IF_ERROR(ValidateFleetSpec(f));
  return f;
}

StatusOr<FleetSpec> ReadFleetSpec(const std::string& path) {
  V2V_ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  auto f = FleetSpecFromJson(text);
  if (!f.ok()) return Status(f.status().code(), path + ": " + f.status().message());
  return f;
}

}  // namespace v2v::vehicle
