#include "vehicle/node_run.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "runtime/node/dds_sensor_source.h"
#include "runtime/sim_clock.h"
#include "runtime/transport/security.h"
#include "sim/labels.h"
#include "sim/scene.h"
#include "vehicle/experiment_config.h"
#include "vehicle/sim_sensor_source.h"
#include "vehicle/sweep_recording.h"

namespace v2v::vehicle {
namespace {

// The node's sensor; a live one (dds) runs the node on the wall clock.
StatusOr<std::unique_ptr<runtime::SensorSource>> MakeSensor(const NodeSpec& s, const sim::Scene* scene, const perception::BevGrid& grid,
                                                            runtime::NodeOptions& o) {
  if (s.sensor == "dds") {
    runtime::DdsSensorOptions d;
    d.vendor = o.vendor;
    d.transport = o.transport;
    d.cloud_topic = s.cloud_topic;
    d.odometry_topic = s.odometry_topic;
    d.period_ns = static_cast<int64_t>(s.sensor_period_ms * 1e6);
    d.footprint = RotatedBox{Eigen::Vector2d::Zero(), s.footprint_length_m, s.footprint_width_m, 0.0};
    o.epoch_unix_ns = 0;  // a live sensor runs on the wall clock
    o.time_scale = 1.0;
    o.max_sweeps = s.frames;
    V2V_ASSIGN_OR_RETURN(auto source, runtime::DdsSensorSource::Create(d));
    return std::unique_ptr<runtime::SensorSource>(std::move(source));
  }
  if (s.sensor == "recording") {
    V2V_ASSIGN_OR_RETURN(auto recording, ReadSweepRecording(s.recording));
    return std::unique_ptr<runtime::SensorSource>(ReplaySource(std::move(recording)));
  }
  V2V_ASSIGN_OR_RETURN(auto source, SimSensorSource::Create(*scene, static_cast<int>(s.id), s.first_frame, s.frames, s.pipeline.options.threads));
  if (s.prerender && s.frames <= kMaxPrerenderedSweeps && s.pipeline.method != "synthetic") {  // synthetic frames sense nothing
    const auto t0 = std::chrono::steady_clock::now();
    V2V_ASSIGN_OR_RETURN(auto pre, PrerenderedSimSensor::Create(std::move(source), grid.past_sweeps));
    std::fprintf(stderr, "node %u: ray-cast %zu sweeps before the epoch in %.1f s (sensing apart from the run)\n", s.id,
                 pre->sweeps_cast(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (s.epoch_ns != 0 && runtime::SimClock::WallNowNs() > s.epoch_ns)  // a given epoch (without one, it is set after this)
      std::fprintf(stderr, "node %u: the pre-render ended %.1f s after the epoch: the first sweeps are late (raise the fleet's --startup)\n",
                   s.id, static_cast<double>(runtime::SimClock::WallNowNs() - s.epoch_ns) * 1e-9);
    return std::unique_ptr<runtime::SensorSource>(std::move(pre));
  }
  return std::unique_ptr<runtime::SensorSource>(std::move(source));
}

Status ApplyLink(const LinkSpec& l, runtime::NodeOptions& o) {
  V2V_ASSIGN_OR_RETURN(o.link.policy, runtime::ParseLinkPolicy(l.link));
  o.link.rate_scale = l.rate_scale;
  if (l.rate_mbps > 0) o.link.rate_table = {{0.0, l.rate_mbps}};
  if (l.range_m > 0) {
    o.link.range_m = l.range_m;
    o.link.carrier_sense_range_m = std::max(o.link.carrier_sense_range_m, 2 * l.range_m);
  }
  if (l.fragment_loss >= 0) o.link.per_near = o.link.per_at_range = l.fragment_loss;
  if (l.jitter_ms >= 0) o.link.jitter_sigma_s = l.jitter_ms * 1e-3;
  o.window.window_ns = static_cast<int64_t>(l.window_ms * 1e6);
  return Status::Ok();
}

// What `v2v score --mcap` needs to rebuild the scenario and its ground truth.
std::string McapRunJson(const NodeSpec& s) {
  const nlohmann::json run{{"id", s.id}, {"seed", s.seed}, {"fleet", s.fleet}, {"first_frame", s.first_frame}, {"frames", s.frames},
                           {"method", s.pipeline.method}, {"sensor", s.sensor}, {"config", s.config},
                           {"sync_triggers", s.pipeline.sync_triggers}};
  return run.dump();
}

}  // namespace

StatusOr<runtime::NodeSummary> RunVehicleNode(const NodeSpec& s, const std::function<void(runtime::VehicleNode*)>& on_node) {
  V2V_RETURN_IF_ERROR(ValidateNodeSpec(s));
  V2V_ASSIGN_OR_RETURN(ExperimentConfig config, LoadExperimentConfig(s.config));
  if (s.pipeline.sync_triggers) config.sim.sdv.max_trigger_offset_s = 0;
  std::optional<sim::Scene> scene;
  if (s.sensor == "sim") scene = sim::GenerateScene(config.sim, s.seed);
  runtime::NodeOptions o;
  o.id = s.id;
  o.fleet = s.fleet;
  o.epoch_unix_ns = s.epoch_ns != 0 ? s.epoch_ns : runtime::SimClock::WallNowNs() + 1'000'000'000;
  o.time_scale = s.time_scale;
  V2V_ASSIGN_OR_RETURN(o.vendor, runtime::ParseVendor(s.dds));
  o.transport.domain_id = s.domain;
  o.transport.config_file = s.dds_config;
  if (!s.secure.empty()) {
    V2V_ASSIGN_OR_RETURN(o.transport.security, runtime::FleetPkiIdentity(s.secure, "vehicle_" + std::to_string(s.id)));
  }
  V2V_RETURN_IF_ERROR(ApplyLink(s.link, o));
  V2V_ASSIGN_OR_RETURN(std::unique_ptr<runtime::SensorSource> source, MakeSensor(s, scene ? &*scene : nullptr, config.grid, o));
  // Without a given epoch, sim time 0 is 1 s after the sensor is ready (a pre-render takes a while).
  if (s.epoch_ns == 0 && s.sensor == "sim" && s.prerender) o.epoch_unix_ns = runtime::SimClock::WallNowNs() + 1'000'000'000;
  if (s.sensor == "recording" && s.epoch_ns == 0)  // its first sweep starts 1 s from now (a live run's stamps are Unix times)
    o.epoch_unix_ns = runtime::SimClock::WallNowNs() + 1'000'000'000 -
                      static_cast<int64_t>(static_cast<double>(source->Schedule().front().start_ns) / o.time_scale);
  runtime::SensorSource* sensor = source.get();
  std::unique_ptr<RecordingSensorSource> recorder;
  if (!s.record_sweeps.empty()) {
    V2V_ASSIGN_OR_RETURN(recorder, RecordingSensorSource::Create(*source, s.record_sweeps));
    sensor = recorder.get();
  }
  o.window.max_age_ns = std::max<int64_t>(o.window.max_age_ns, o.window.window_ns + sensor->SweepPeriodNs());
  o.link.seed = s.seed;
  o.metrics_path = s.metrics;
  o.topic_suffix = s.topic_suffix;
  o.writer_registry_dir = s.writer_registry;
  o.ros2_objects_topic = s.ros2_objects;
  o.ros2_min_score = s.ros2_min_score;
  o.mcap_path = s.mcap;
  if (!s.mcap.empty()) o.mcap_run_json = McapRunJson(s);
  if (!s.mcap.empty() && scene) {  // the simulator knows the truth: the recording draws it
    const sim::Scene* sc = &*scene;
    const int ego = static_cast<int>(s.id);
    const std::vector<int> sdvs(o.fleet.begin(), o.fleet.end());
    o.ground_truth = [sc, ego, sdvs](int frame) {
      std::vector<runtime::GroundTruthBox> boxes;
      for (const sim::ObjectLabel& l : sim::LabelFrame(*sc, frame, ego, sdvs).objects) boxes.push_back({l.box, l.height, l.is_sdv});
      return boxes;
    };
  }
  std::unique_ptr<runtime::SweepProcessor> processor;
  if (s.pipeline.method == "synthetic") {
    auto synthetic = std::make_unique<runtime::SyntheticProcessor>(static_cast<size_t>(s.payload_bytes));
    synthetic->set_sender(s.id);
    processor = std::move(synthetic);
  } else {
    PipelineOptions po = s.pipeline.options;
    V2V_ASSIGN_OR_RETURN(po.method, aggregation::ParseMethod(s.pipeline.method));
    po.send_seed = s.seed;
    V2V_ASSIGN_OR_RETURN(processor, VehiclePipeline::Create(po, *sensor, config.grid, static_cast<int>(s.id)));
  }
  V2V_ASSIGN_OR_RETURN(std::unique_ptr<runtime::VehicleNode> node, runtime::VehicleNode::Create(o, *sensor, std::move(processor)));
  if (on_node) on_node(node.get());
  auto summary = node->Run();
  if (on_node) on_node(nullptr);
  return summary;
}

}  // namespace v2v::vehicle
