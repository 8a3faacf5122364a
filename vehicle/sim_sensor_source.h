// The V2V-Sim sensor of one SDV behind the runtime's SensorSource seam: its sweeps ray-cast
// at its own trigger times (rolling shutter), its pose from its track, sweep k's start from
// the scene. What a `v2v node` senses in emulation; a live node plugs another source in.
#pragma once

#include <memory>

#include "core/status.h"
#include "runtime/node/sensor_source.h"
#include "sim/scene.h"

namespace v2v::vehicle {

class SimSensorSource final : public runtime::SensorSource {
 public:
  // Sweeps [first_frame, first_frame + num_frames) of actor `actor`, cast on `threads`
  // threads. `scene` must outlive the source. Errors: no such actor, a parked one, frames
  // outside the snippet.
  static StatusOr<std::unique_ptr<SimSensorSource>> Create(const sim::Scene& scene, int actor, int first_frame,
                                                           int num_frames, int threads = 1);
  ~SimSensorSource() override;

  int64_t SweepPeriodNs() const override;
  const std::vector<runtime::SweepSlot>& Schedule() const override;
  Se2 EgoPose(int64_t t_ns) const override;
  // Casts the sweep (no cache: the pipeline keeps the past sweeps it fuses).
  StatusOr<runtime::SensorSweep> Sweep(int64_t start_ns) override;
  RotatedBox EgoFootprint() const override;

 private:
  SimSensorSource() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace v2v::vehicle
