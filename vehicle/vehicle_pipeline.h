// VehiclePipeline: the real perception stack of one SDV inside `v2v node`, behind the
// runtime's SweepProcessor seam (torch-free header; libtorch stays in the .cc).
//
// Produce (sweep end): this vehicle's sweep from its SensorSource (V2V-Sim's ray caster in
// emulation; the past sweeps are kept, not asked again) -> BEV of the past 5 sweeps ->
// backbone -> z, then the message its method sends (aggregation/method.h lists them; the
// sender side of aggregation/fusion_method.h makes them).
// Fuse (deadline): the receiver of aggregation/fusion_method.h — exactly what `v2v eval`
// runs offline — on the window's frames; what cannot be fused is dropped and counted by
// reason (Rejections()).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aggregation/method.h"
#include "core/status.h"
#include "perception/bev_grid.h"
#include "runtime/node/sensor_source.h"
#include "runtime/node/sweep_processor.h"

namespace v2v::vehicle {

// The method registry is aggregation/method.h; the models and settings are MethodOptions'.
struct PipelineOptions : aggregation::MethodOptions {
  aggregation::Method method = aggregation::Method::kV2VNetCodec;
  int threads = 1;  // libtorch threads of this process
  // The mixed method's per-sweep draw of what to send (aggregation::SendKind): the scene
  // seed in emulation, so the fleet draws what `v2v eval` draws.
  uint64_t send_seed = 0;
};

class VehiclePipeline final : public runtime::SweepProcessor {
 public:
  // Loads the models the method needs (clear error if a file is missing or does not match
  // the grid). `sensor` (this vehicle's) must outlive the pipeline; `actor` is its id.
  static StatusOr<std::unique_ptr<VehiclePipeline>> Create(const PipelineOptions& options,
                                                           runtime::SensorSource& sensor,
                                                           const perception::BevGrid& grid, int actor);
  ~VehiclePipeline() override;

  StatusOr<runtime::OutgoingMessage> Produce(int frame, int64_t sweep_start_ns) override;
  StatusOr<runtime::DetectionFrame> Fuse(int frame, int64_t sweep_start_ns,
                                         const std::vector<runtime::FusedFrame>& inputs) override;
  // sense, voxelize, backbone, encode, decode, aggregate, head (thread CPU ms, cumulative).
  std::vector<std::pair<std::string, double>> StageCpuMs() const override;
  std::vector<std::pair<std::string, uint64_t>> Rejections() const override;
  runtime::RejectReason Admit(const runtime::AnyMessage& m) const override;
  std::vector<runtime::SensorPoint> SensedPoints(int64_t sweep_start_ns) const override;
  // How often each stage ran (same names and order as StageCpuMs).
  std::vector<std::pair<std::string, uint64_t>> StageRuns() const;

 private:
  VehiclePipeline() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace v2v::vehicle
