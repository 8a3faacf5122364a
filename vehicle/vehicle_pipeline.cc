#include "vehicle/vehicle_pipeline.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "aggregation/fused_pnp.h"
#include "aggregation/output_fusion.h"
#include "aggregation/train/fusion_example.h"
#include "compression/draco_lidar_codec.h"
#include "compression/feature_codec.h"
#include "compression/learned/learned_codec.h"
#include "core/se3.h"
#include "perception/targets.h"
#include "sim/labels.h"
#include "sim/lidar.h"
#include "sim/random.h"

namespace v2v::vehicle {
namespace {

using aggregation::VehicleSweeps;
using perception::ScoredDetection;

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

Se2 ToSe2(const runtime::Pose6& p) {
  return Se3(Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz), Eigen::Vector3d(p.x, p.y, p.z)).ToSe2();
}

// Whether a vehicle of method m sends or must decode `part` (a mixed fleet's vehicles send
// LiDAR, learned-codec features or outputs).
bool Uses(FleetMethod m, FleetMethod part) {
  return m == part || (m == FleetMethod::kMixed && (part == FleetMethod::kLidar || part == FleetMethod::kV2VNetCodec ||
                                                    part == FleetMethod::kOutput));
}

enum Stage { kSense, kVoxelize, kBackbone, kEncode, kDecode, kAggregate, kHead, kNumStages };
constexpr const char* kStageNames[kNumStages] = {"sense", "voxelize", "backbone", "encode", "decode", "aggregate", "head"};

}  // namespace

StatusOr<FleetMethod> ParseFleetMethod(const std::string& name) {
  for (size_t i = 0; i < std::size(kFleetMethodNames); ++i)
    if (name == kFleetMethodNames[i]) return static_cast<FleetMethod>(i);
  return InvalidArgumentError("unknown method '" + name + "' (nofusion, output, lidar, v2vnet, v2vnet+codec, v2vnet+quant8, mixed)");
}

const char* FleetMethodName(FleetMethod m) { return kFleetMethodNames[static_cast<size_t>(m)]; }

FleetMethod MixedChoice(uint64_t scene_seed, int actor, int frame) {
  static constexpr FleetMethod kChoices[] = {FleetMethod::kLidar, FleetMethod::kV2VNetCodec, FleetMethod::kOutput};
  return kChoices[sim::HashSeed(scene_seed, {0x313, static_cast<uint64_t>(actor), static_cast<uint64_t>(frame)}) % 3];
}

runtime::Detection ToWire(const ScoredDetection& d) {
  runtime::Detection w;
  w.x = static_cast<float>(d.box.center.x());
  w.y = static_cast<float>(d.box.center.y());
  w.length = static_cast<float>(d.box.length);
  w.width = static_cast<float>(d.box.width);
  w.heading = static_cast<float>(d.box.heading);
  w.score = static_cast<float>(d.score);
  for (int i = 0; i < kNumWaypoints; ++i) {
    w.waypoints[static_cast<size_t>(2 * i)] = static_cast<float>(d.forecast.waypoints[static_cast<size_t>(i)].x());
    w.waypoints[static_cast<size_t>(2 * i + 1)] = static_cast<float>(d.forecast.waypoints[static_cast<size_t>(i)].y());
  }
  return w;
}

ScoredDetection FromWire(const runtime::Detection& w) {
  ScoredDetection d;
  d.box = RotatedBox{Eigen::Vector2d(w.x, w.y), w.length, w.width, w.heading};
  d.score = w.score;
  for (int i = 0; i < kNumWaypoints; ++i)
    d.forecast.waypoints[static_cast<size_t>(i)] =
        Eigen::Vector2d(w.waypoints[static_cast<size_t>(2 * i)], w.waypoints[static_cast<size_t>(2 * i + 1)]);
  return d;
}

struct VehiclePipeline::Impl {
  PipelineOptions o;
  const sim::Scene* scene = nullptr;
  perception::BevGrid grid;
  int actor = 0;
  RotatedBox footprint;  // this vehicle's box in its own frame
  int64_t period_ns = 100'000'000;
  std::unique_ptr<sim::RayCaster> caster;
  perception::PnpNet single{nullptr};
  aggregation::FusedPnp fused{nullptr};
  std::unique_ptr<compression::LearnedCodec> codec;
  std::unique_ptr<compression::FeatureCodec> raw = compression::MakeRawCodec();
  // Torch-free and model-free: every feature receiver can decode it.
  std::unique_ptr<compression::FeatureCodec> quant8 = compression::MakeQuantZstdCodec();

  // Own sweeps by start time (the past ones are reused, not recast).
  std::map<int64_t, std::pair<std::vector<perception::BevPoint>, Se2>> own_sweeps;
  // The current sweep's state between Produce and Fuse.
  int own_frame = -1;
  VehicleSweeps own;
  std::vector<float> own_bev;
  torch::Tensor own_z;  // from the backbone V2VNet was trained on (fused_pnp.h) when it runs
  // LiDAR senders' decoded sweeps: sender -> start -> (points in its frame, reported pose).
  std::map<uint32_t, std::map<int64_t, std::pair<std::vector<perception::BevPoint>, Se2>>> lidar_history;

  double stage_ms[kNumStages] = {};
  std::map<std::string, uint64_t> rejected;

  struct Timer {
    double* slot;
    double t0 = ThreadCpuMs();
    ~Timer() { *slot += ThreadCpuMs() - t0; }
  };
  Timer Time(Stage s) { return Timer{&stage_ms[s]}; }

  // What this vehicle publishes never includes itself (perception/own_footprint.h).
  std::vector<ScoredDetection> Detect(perception::OutputNetwork& head, const torch::Tensor& z) {
    auto t = Time(kHead);
    perception::DecodeOptions d;
    d.own_footprint = footprint;
    return perception::DetectOnZ(grid, head, z, d);
  }

  torch::Tensor Backbone(const std::vector<float>& bev, perception::LidarBackbone& backbone) {
    auto t = Time(kBackbone);
    const torch::Tensor x = torch::from_blob(const_cast<float*>(bev.data()), {1, grid.Channels(), grid.Rows(), grid.Cols()});
    return backbone->forward(x).contiguous();
  }
  torch::Tensor Backbone(const std::vector<float>& bev) { return Backbone(bev, aggregation::V2VNetBackbone(fused, single)); }
  // The single-vehicle network's own z, for the detections an output sender publishes.
  torch::Tensor SingleZ() { return fused && fused->backbone ? Backbone(own_bev, single->backbone) : own_z; }

  // The sweeps start, start - period, ... of this vehicle, as aggregation::CastVehicle
  // would cast them (the same ray caster calls, so the same points).
  void Sense(int64_t start_ns) {
    auto t = Time(kSense);
    own = VehicleSweeps{};
    own.actor = actor;
    own.start = SimTime::FromNanoseconds(start_ns);
    for (int k = 0; k < grid.past_sweeps; ++k) {
      const int64_t s = start_ns - period_ns * k;
      auto it = own_sweeps.find(s);
      if (it == own_sweeps.end()) {
        const sim::LidarSweep sw = caster->Cast(actor, SimTime::FromNanoseconds(s), o.threads);
        std::vector<perception::BevPoint> pts;
        pts.reserve(sw.points.size());
        for (const sim::LidarPoint& p : sw.points) pts.push_back({p.x, p.y, p.z, p.intensity});
        it = own_sweeps.emplace(s, std::make_pair(std::move(pts), sw.pose.ToSe2())).first;
      }
      own.sweeps.push_back(it->second.first);
      own.sweep_poses.push_back(it->second.second);
    }
    own.pose = own.sweep_poses[0];
    own_sweeps.erase(own_sweeps.begin(), own_sweeps.lower_bound(start_ns - period_ns * (grid.past_sweeps - 1)));
  }

  Status Perceive(int frame, int64_t start_ns) {
    Sense(start_ns);
    {
      auto t = Time(kVoxelize);
      own_bev = aggregation::VoxelizeOwn(grid, own);
    }
    own_z = Backbone(own_bev);
    own_frame = frame;
    return Status::Ok();
  }

  StatusOr<runtime::OutgoingMessage> Produce(int frame, int64_t start_ns) {
    torch::NoGradGuard no_grad;
    V2V_RETURN_IF_ERROR(Perceive(frame, start_ns));
    FleetMethod send = o.method == FleetMethod::kMixed ? MixedChoice(scene->seed, actor, frame) : o.method;
    switch (send) {
      case FleetMethod::kNoFusion:
      case FleetMethod::kMixed:
        return runtime::OutgoingMessage();
      case FleetMethod::kOutput: {
        runtime::DetectionFrame d;
        for (const ScoredDetection& s : aggregation::OutputMessage(Detect(single->head, SingleZ()), o.output_min_score))
          d.detections.push_back(ToWire(s));
        return runtime::OutgoingMessage(std::move(d));
      }
      case FleetMethod::kLidar: {
        auto t = Time(kEncode);
        std::vector<compression::LidarPoint> pts;
        pts.reserve(own.sweeps[0].size());
        for (const auto& p : own.sweeps[0]) pts.push_back({p.x, p.y, p.z, p.intensity});
        compression::DracoOptions dopt;
        dopt.position_bits = o.draco_bits;
        runtime::LidarFrame l;
        V2V_ASSIGN_OR_RETURN(l.payload, compression::EncodeLidarDraco(pts, dopt));
        l.codec_id = static_cast<uint16_t>(runtime::LidarCodecId::kDraco);
        l.num_points = static_cast<uint32_t>(pts.size());
        return runtime::OutgoingMessage(std::move(l));
      }
      case FleetMethod::kV2VNet:
      case FleetMethod::kV2VNetQuant8:
      case FleetMethod::kV2VNetCodec: {
        auto t = Time(kEncode);
        runtime::FeatureFrame f;
        f.channels = static_cast<uint32_t>(own_z.size(1));
        f.height = static_cast<uint32_t>(own_z.size(2));
        f.width = static_cast<uint32_t>(own_z.size(3));
        if (send == FleetMethod::kV2VNet) {
          // Raw float32 on the wire is the bare little-endian tensor (validation checks C*H*W*4).
          f.codec_id = static_cast<uint16_t>(runtime::FeatureCodecId::kRawFloat32);
          f.bitstream.resize(static_cast<size_t>(own_z.numel()) * sizeof(float));
          std::memcpy(f.bitstream.data(), own_z.data_ptr<float>(), f.bitstream.size());
        } else {
          const bool learned = send == FleetMethod::kV2VNetCodec;
          f.codec_id = static_cast<uint16_t>(learned ? runtime::FeatureCodecId::kLearnedHyperprior
                                                     : runtime::FeatureCodecId::kQuantZstd);
          compression::FeatureMap map{static_cast<int>(f.channels), static_cast<int>(f.height), static_cast<int>(f.width),
                                      std::vector<float>(own_z.data_ptr<float>(), own_z.data_ptr<float>() + own_z.numel())};
          if (learned) {
            V2V_ASSIGN_OR_RETURN(f.bitstream, codec->Encode(map));
          } else {
            V2V_ASSIGN_OR_RETURN(f.bitstream, quant8->Encode(map));
          }
        }
        return runtime::OutgoingMessage(std::move(f));
      }
    }
    return runtime::OutgoingMessage();
  }

  void Reject(const std::string& why) { ++rejected[why]; }

  // A FeatureFrame's ẑ as 1 x C x H x W, or nothing (counted) if it cannot be fused.
  std::optional<torch::Tensor> DecodeFeatures(const runtime::FeatureFrame& f) {
    auto t = Time(kDecode);
    if (!fused) return Reject("features_without_v2vnet"), std::nullopt;
    const auto shape = own_z.sizes();
    if (f.channels != shape[1] || f.height != shape[2] || f.width != shape[3]) return Reject("feature_shape"), std::nullopt;
    if (f.codec_id == static_cast<uint16_t>(runtime::FeatureCodecId::kRawFloat32)) {
      if (f.bitstream.size() != static_cast<size_t>(own_z.numel()) * sizeof(float)) return Reject("feature_shape"), std::nullopt;
      torch::Tensor z = torch::empty(shape);
      std::memcpy(z.data_ptr<float>(), f.bitstream.data(), f.bitstream.size());
      if (!torch::isfinite(z).all().item<bool>()) return Reject("feature_not_finite"), std::nullopt;
      return z;
    }
    const bool is_quant8 = f.codec_id == static_cast<uint16_t>(runtime::FeatureCodecId::kQuantZstd);
    if (!is_quant8 && (f.codec_id != static_cast<uint16_t>(runtime::FeatureCodecId::kLearnedHyperprior) || !codec))
      return Reject("feature_codec_unavailable"), std::nullopt;
    StatusOr<compression::FeatureMap> map = is_quant8 ? quant8->Decode(f.bitstream.data(), f.bitstream.size())
                                                      : codec->Decode(f.bitstream.data(), f.bitstream.size());
    if (!map.ok()) return Reject("feature_decode"), std::nullopt;
    if (map->channels != shape[1] || map->height != shape[2] || map->width != shape[3])
      return Reject("feature_shape"), std::nullopt;
    return torch::from_blob(map->data.data(), shape).clone();
  }

  // A LiDAR sender's sweeps (this message's and its earlier ones, as received) for
  // VoxelizeMerged, or nothing (counted).
  std::optional<VehicleSweeps> DecodeLidar(uint32_t sender, const runtime::LidarFrame& l) {
    auto t = Time(kDecode);
    auto& hist = lidar_history[sender];
    const int64_t start = l.header.sweep_start_ns;
    if (!hist.count(start)) {
      if (l.codec_id != static_cast<uint16_t>(runtime::LidarCodecId::kDraco)) return Reject("lidar_codec_unavailable"), std::nullopt;
      StatusOr<std::vector<compression::LidarPoint>> pts = compression::DecodeLidarDraco(l.payload.data(), l.payload.size());
      if (!pts.ok()) return Reject("lidar_decode"), std::nullopt;
      std::vector<perception::BevPoint> b;
      b.reserve(pts->size());
      for (const auto& p : *pts) b.push_back({p.x, p.y, p.z, p.intensity});
      hist[start] = {std::move(b), ToSe2(l.header.pose)};
      hist.erase(hist.begin(), hist.lower_bound(start - period_ns * (grid.past_sweeps + 5)));
    }
    VehicleSweeps v;
    v.actor = static_cast<int>(sender);
    v.start = SimTime::FromNanoseconds(start);
    v.pose = hist[start].second;
    for (int k = 0; k < grid.past_sweeps; ++k) {
      auto it = hist.find(start - period_ns * k);
      v.sweeps.push_back(it == hist.end() ? std::vector<perception::BevPoint>() : it->second.first);
      v.sweep_poses.push_back(it == hist.end() ? v.pose : it->second.second);
    }
    return v;
  }

  StatusOr<runtime::DetectionFrame> Fuse(int frame, int64_t start_ns, const std::vector<runtime::FusedFrame>& inputs) {
    torch::NoGradGuard no_grad;
    if (own_frame != frame) V2V_RETURN_IF_ERROR(Perceive(frame, start_ns));
    std::vector<VehicleSweeps> lidar;
    std::vector<Se2> lidar_told;
    std::vector<aggregation::SenderInput> features;
    std::vector<aggregation::SenderDetections> outputs;
    const bool fuses = o.method != FleetMethod::kNoFusion;
    for (const runtime::FusedFrame& in : inputs) {
      if (!fuses) {
        Reject("no_fusion");
        continue;
      }
      const double dt_s = static_cast<double>(in.delta_t_ns) * 1e-9;
      const Se2 T_k_i = ToSe2(in.relative_pose);
      if (const auto* f = std::get_if<runtime::FeatureFrame>(in.message)) {
        if (auto z = DecodeFeatures(*f)) features.push_back({*z, dt_s, T_k_i});
      } else if (const auto* l = std::get_if<runtime::LidarFrame>(in.message)) {
        if (auto v = DecodeLidar(in.sender, *l)) {
          lidar.push_back(std::move(*v));
          lidar_told.push_back(ToSe2(in.sender_pose));
        }
      } else if (const auto* d = std::get_if<runtime::DetectionFrame>(in.message)) {
        aggregation::SenderDetections s{{}, T_k_i, dt_s};
        for (const runtime::Detection& w : d->detections) s.detections.push_back(FromWire(w));
        outputs.push_back(std::move(s));
      } else {
        Reject("unknown_message");
      }
    }
    // As fusion_eval.cc: LiDAR into the BEV, features through V2VNet, outputs merged last.
    torch::Tensor z = own_z;
    if (!lidar.empty()) {
      std::vector<const VehicleSweeps*> ptrs;
      for (const VehicleSweeps& v : lidar) ptrs.push_back(&v);
      std::vector<float> bev;
      {
        auto t = Time(kVoxelize);
        bev = aggregation::VoxelizeMerged(grid, own, ptrs, lidar_told);
      }
      z = Backbone(bev);
    }
    std::vector<ScoredDetection> dets;
    if (fused) {
      aggregation::AggregationStats st;
      {
        auto t = Time(kAggregate);
        z = fused->v2vnet->forward(z, features, &st);
      }
      for (int r = 0; r < static_cast<int>(aggregation::SenderRejection::kCount); ++r)
        if (st.rejected[r])
          rejected[std::string("v2vnet_") + aggregation::SenderRejectionName(static_cast<aggregation::SenderRejection>(r))] +=
              static_cast<uint64_t>(st.rejected[r]);
      dets = Detect(fused->head, z);
    } else {
      dets = Detect(single->head, z);
    }
    if (!outputs.empty()) {
      auto t = Time(kAggregate);
      aggregation::OutputFusionOptions f;
      f.own_footprint = footprint;
      dets = aggregation::FuseOutputs(dets, outputs, f);
    }
    runtime::DetectionFrame out;
    for (const ScoredDetection& d : dets) out.detections.push_back(ToWire(d));
    return out;
  }
};

StatusOr<std::unique_ptr<VehiclePipeline>> VehiclePipeline::Create(const PipelineOptions& o, const sim::Scene& scene,
                                                                   const perception::BevGrid& grid, int actor) {
  if (actor < 0 || static_cast<size_t>(actor) >= scene.actors.size())
    return InvalidArgumentError("pipeline: vehicle " + std::to_string(actor) + " is not in the scene");
  if (o.threads < 1) return InvalidArgumentError("pipeline: threads must be >= 1");
  if (o.draco_bits < 1 || o.draco_bits > 30) return InvalidArgumentError("pipeline: Draco bits must be in 1..30");
  if (!(o.output_min_score >= 0 && o.output_min_score < 1))
    return InvalidArgumentError("pipeline: Output Fusion's send score must be in [0, 1)");
  std::unique_ptr<VehiclePipeline> p(new VehiclePipeline());
  auto m = std::make_unique<Impl>();
  m->o = o;
  m->scene = &scene;
  m->grid = grid;
  m->actor = actor;
  m->footprint = sim::OwnFootprint(scene, actor);
  m->period_ns = 1'000'000'000LL / scene.config.snippet.frame_rate_hz;
  at::set_num_threads(o.threads);
  m->caster = std::make_unique<sim::RayCaster>(scene);
  // A LiDAR Fusion vehicle detects on its (merged) BEV with the detector trained for it.
  const std::string& single = o.method == FleetMethod::kLidar && !o.lidar_weights.empty() ? o.lidar_weights : o.backbone_weights;
  V2V_ASSIGN_OR_RETURN(m->single, perception::LoadPnpNet(single, grid, o.z_channels));
  if (Uses(o.method, FleetMethod::kV2VNet) || Uses(o.method, FleetMethod::kV2VNetCodec) ||
      Uses(o.method, FleetMethod::kV2VNetQuant8)) {
    V2V_ASSIGN_OR_RETURN(m->fused, aggregation::LoadFusedPnp(o.fusion_weights, grid));
    if (m->fused->v2vnet->config.z_channels != o.z_channels)
      return InvalidArgumentError("pipeline: V2VNet model " + o.fusion_weights + " does not match z channels");
  }
  if (Uses(o.method, FleetMethod::kV2VNetCodec)) {
    V2V_ASSIGN_OR_RETURN(m->codec, compression::LoadLearnedCodec(o.codec_weights));
    if (m->codec->shape().z_channels != o.z_channels)
      return InvalidArgumentError("pipeline: codec model " + o.codec_weights + " does not match z channels");
  }
  m->single->eval();
  if (m->fused) m->fused->eval();
  p->impl_ = std::move(m);
  return p;
}

VehiclePipeline::~VehiclePipeline() = default;

StatusOr<runtime::OutgoingMessage> VehiclePipeline::Produce(int frame, int64_t start) { return impl_->Produce(frame, start); }

StatusOr<runtime::DetectionFrame> VehiclePipeline::Fuse(int frame, int64_t start, const std::vector<runtime::FusedFrame>& in) {
  return impl_->Fuse(frame, start, in);
}

std::vector<std::pair<std::string, double>> VehiclePipeline::StageCpuMs() const {
  std::vector<std::pair<std::string, double>> v;
  for (int s = 0; s < kNumStages; ++s) v.emplace_back(kStageNames[s], impl_->stage_ms[s]);
  return v;
}

std::vector<std::pair<std::string, uint64_t>> VehiclePipeline::Rejections() const {
  return {impl_->rejected.begin(), impl_->rejected.end()};
}

}  // namespace v2v::vehicle
