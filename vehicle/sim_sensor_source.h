// The V2V-Sim sensor of one SDV behind the runtime's SensorSource seam: its sweeps ray-cast
// at its own trigger times (rolling shutter), its pose from its track, sweep k's start from
// the scene. What a `v2v node` senses in emulation; a live node plugs another source in.
#pragma once

#include <map>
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

// `v2v node --prerender`: the V2V-Sim sensor with every sweep the pipeline will ask for cast
// at creation (before the node's epoch) — for each scheduled start s, s - k * period for
// k < past_sweeps (VehiclePipeline's Sense), before frame 0 too — and served from memory,
// each handed out once and then freed. Everything else (schedule, ego pose, footprint, a
// start not cast or asked for again) goes to the live sensor, so a node sees exactly what
// casting live gives it. Ray casting is the emulator's cost, not the vehicle's.
class PrerenderedSimSensor final : public runtime::SensorSource {
 public:
  static StatusOr<std::unique_ptr<PrerenderedSimSensor>> Create(std::unique_ptr<SimSensorSource> live, int past_sweeps);
  size_t sweeps_cast() const { return cast_count_; }

  int64_t SweepPeriodNs() const override { return live_->SweepPeriodNs(); }
  const std::vector<runtime::SweepSlot>& Schedule() const override { return live_->Schedule(); }
  Se2 EgoPose(int64_t t_ns) const override { return live_->EgoPose(t_ns); }
  StatusOr<runtime::SensorSweep> Sweep(int64_t start_ns) override;
  RotatedBox EgoFootprint() const override { return live_->EgoFootprint(); }

 private:
  PrerenderedSimSensor() = default;
  std::unique_ptr<SimSensorSource> live_;
  std::map<int64_t, runtime::SensorSweep> cast_;
  size_t cast_count_ = 0;
};

}  // namespace v2v::vehicle
