// VehiclePipeline: the real perception stack of one SDV inside `v2v node`, behind the
// runtime's SweepProcessor seam (torch-free header; libtorch stays in the .cc).
//
// Produce (sweep end): V2V-Sim ray-casts this vehicle's sweep (rolling shutter, its own
// trigger time; the past sweeps are cached, not recast) -> BEV of the past 5 sweeps ->
// backbone -> z, then what the fleet's method sends:
//   nofusion      nothing
//   output        DetectionFrame of its own single-vehicle detections (shared-outputs topic)
//   lidar         LidarFrame: the current sweep, Draco-coded
//   v2vnet        FeatureFrame: z as raw float32
//   v2vnet+codec  FeatureFrame: z through the learned hyperprior codec (rANS bitstream)
//   mixed         one of lidar / v2vnet+codec / output, fixed per vehicle and frame (MixedChoice)
//   v2vnet+quant8 FeatureFrame: z quantised to 8 bits + zstd (the baseline codec; ~33x larger
//                 than the learned one: the message-size point between it and raw)
// Fuse (deadline): decode each window frame, then exactly what `v2v eval` does offline
// (aggregation/train/fusion_eval.cc): LiDAR senders' sweeps merged into the BEV (the
// sender's past sweeps are its earlier LidarFrames), feature senders through V2VNet with
// their Δt and relative pose, output senders' boxes merged by Output Fusion. An input that
// does not decode, has the wrong shape, or that the method has no model for is dropped and
// counted by reason (Rejections()); the rest is fused.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aggregation/output_fusion.h"
#include "core/status.h"
#include "perception/bev_grid.h"
#include "perception/metrics.h"
#include "runtime/node/sweep_processor.h"
#include "sim/scene.h"

namespace v2v::vehicle {

enum class FleetMethod : uint8_t { kNoFusion = 0, kOutput, kLidar, kV2VNet, kV2VNetCodec, kMixed, kV2VNetQuant8 };
inline constexpr const char* kFleetMethodNames[] = {"nofusion", "output", "lidar", "v2vnet", "v2vnet+codec", "mixed",
                                                    "v2vnet+quant8"};

StatusOr<FleetMethod> ParseFleetMethod(const std::string& name);
const char* FleetMethodName(FleetMethod m);

// What a mixed-fleet vehicle sends at `frame`: kLidar, kV2VNetCodec or kOutput, 1/3 each.
FleetMethod MixedChoice(uint64_t scene_seed, int actor, int frame);

struct PipelineOptions {
  FleetMethod method = FleetMethod::kV2VNetCodec;
  std::string backbone_weights = "deploy/models/pretrain/model.pt";
  std::string fusion_weights = "deploy/models/delay/model.pt";
  std::string codec_weights = "deploy/models/codec_joint/model.pt";  // matched to fusion_weights' backbone
  // A LiDAR Fusion vehicle's detector (trained on merged sweeps, `v2v train --stage lidar`);
  // empty: the single-vehicle network. As `v2v eval`'s lidar_weights.
  std::string lidar_weights = "deploy/models/lidar/model.pt";
  int draco_bits = 11;  // LiDAR Fusion's Draco position bits (as `v2v eval`)
  double output_min_score = aggregation::kOutputSendMinScore;  // Output Fusion: boxes sent score at least this
  int threads = 1;      // libtorch and ray-casting threads of this process
  int z_channels = 64;
};

// RuntimeDetection <-> ScoredDetection (waypoints as core/trajectory.h: positions in the
// detection's frame every 0.5 s).
runtime::Detection ToWire(const perception::ScoredDetection& d);
perception::ScoredDetection FromWire(const runtime::Detection& d);

class VehiclePipeline final : public runtime::SweepProcessor {
 public:
  // Loads the models the method needs (clear error if a file is missing or does not match
  // the grid). `scene` must outlive the pipeline; `actor` is this vehicle.
  static StatusOr<std::unique_ptr<VehiclePipeline>> Create(const PipelineOptions& options, const sim::Scene& scene,
                                                           const perception::BevGrid& grid, int actor);
  ~VehiclePipeline() override;

  StatusOr<runtime::OutgoingMessage> Produce(int frame, int64_t sweep_start_ns) override;
  StatusOr<runtime::DetectionFrame> Fuse(int frame, int64_t sweep_start_ns,
                                         const std::vector<runtime::FusedFrame>& inputs) override;
  // sense, voxelize, backbone, encode, decode, aggregate, head (thread CPU ms, cumulative).
  std::vector<std::pair<std::string, double>> StageCpuMs() const override;
  std::vector<std::pair<std::string, uint64_t>> Rejections() const override;

 private:
  VehiclePipeline() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace v2v::vehicle
