// SensorSource: where a vehicle node gets its own sweeps, its ego pose and its sweep times —
// the seam between the runtime and whatever senses (V2V-Sim in emulation:
// vehicle/sim_sensor_source.h; a recording in memory: RecordedSensorSource below; a live
// driver and localiser in a vehicle stack). The node schedules its sweeps from Schedule()
// and stamps each message with EgoPose(); the processor (vehicle/vehicle_pipeline.h) reads
// the points with Sweep(). Nothing here knows the simulator or tensors.
//
// Contract: Schedule() is in increasing start order, one slot per sweep, start times on the
// source's clock (sim time in emulation); SweepPeriodNs() > 0 is the nominal spacing, the one
// place the node and the pipeline take the sweep rate from; Sweep(t) is the sweep starting at
// t — for sources whose stamps jitter, the one starting nearest t within half a period — and
// kNotFound if there is none (a live source keeps only recent sweeps); points are in the
// vehicle's frame at that sweep's start.
//
// A live source (a vehicle's driver and localiser on DDS: runtime/node/dds_sensor_source.h)
// does not know its schedule up front: IsLive() is true, Schedule() is what has arrived so far,
// Poll() takes new arrivals (their slots, in start order) and its clock is the wall clock (start
// times are Unix ns). Simulated and recorded sources schedule everything at creation.
#pragma once

#include <cstdint>
#include <iterator>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/rotated_box.h"
#include "core/se2.h"
#include "core/status.h"

namespace v2v::runtime {

struct SensorPoint {
  float x = 0, y = 0, z = 0, intensity = 0;
};

struct SensorSweep {
  int64_t start_ns = 0;
  Se2 pose;  // the vehicle's world pose at start_ns
  std::vector<SensorPoint> points;
};

struct SweepSlot {
  int frame = 0;         // the sweep's index: the seq of what the node sends for it
  int64_t start_ns = 0;
};

class SensorSource {
 public:
  virtual ~SensorSource() = default;
  virtual int64_t SweepPeriodNs() const = 0;
  virtual const std::vector<SweepSlot>& Schedule() const = 0;
  virtual Se2 EgoPose(int64_t t_ns) const = 0;
  virtual StatusOr<SensorSweep> Sweep(int64_t start_ns) = 0;
  // The vehicle's own box in its own frame (its detections and the fusion ignore it).
  virtual RotatedBox EgoFootprint() const = 0;

  virtual bool IsLive() const { return false; }
  // Live sources: the sweeps that became available since the last call.
  virtual StatusOr<std::vector<SweepSlot>> Poll() { return std::vector<SweepSlot>{}; }
  // Input the source refused so far, by reason name (reported in the node summary).
  virtual std::vector<std::pair<std::string, uint64_t>> Rejections() const { return {}; }
};

// The sweep of `sweeps` (by start) starting nearest t, if within half a period; else null.
inline const SensorSweep* NearestSweep(const std::map<int64_t, SensorSweep>& sweeps, int64_t t, int64_t period_ns) {
  auto hi = sweeps.lower_bound(t);
  const SensorSweep* best = nullptr;
  int64_t best_d = period_ns / 2 + 1;
  if (hi != sweeps.end() && hi->first - t < best_d) best = &hi->second, best_d = hi->first - t;
  if (hi != sweeps.begin()) {
    auto lo = std::prev(hi);
    if (t - lo->first < best_d) best = &lo->second;
  }
  return best;
}

// Sweeps recorded earlier (from any source), replayed from memory: what a node got is enough
// to run it again. EgoPose(t) is the pose of the latest recorded sweep starting at or before t
// (the first one before any), as the node asks only at sweep starts.
class RecordedSensorSource final : public SensorSource {
 public:
  RecordedSensorSource(int64_t period_ns, std::vector<SweepSlot> schedule, std::vector<SensorSweep> sweeps,
                       RotatedBox footprint)
      : period_ns_(period_ns), schedule_(std::move(schedule)), footprint_(footprint) {
    for (SensorSweep& s : sweeps) sweeps_.emplace(s.start_ns, std::move(s));
  }
  int64_t SweepPeriodNs() const override { return period_ns_; }
  const std::vector<SweepSlot>& Schedule() const override { return schedule_; }
  Se2 EgoPose(int64_t t_ns) const override {
    if (sweeps_.empty()) return Se2(0, 0, 0);
    auto it = sweeps_.upper_bound(t_ns);
    if (it != sweeps_.begin()) --it;
    return it->second.pose;
  }
  StatusOr<SensorSweep> Sweep(int64_t start_ns) override {
    const SensorSweep* s = NearestSweep(sweeps_, start_ns, period_ns_);
    if (s == nullptr) return NotFoundError("no recorded sweep starts within half a period of " + std::to_string(start_ns) + " ns");
    return *s;
  }
  RotatedBox EgoFootprint() const override { return footprint_; }

 private:
  int64_t period_ns_;
  std::vector<SweepSlot> schedule_;
  std::map<int64_t, SensorSweep> sweeps_;
  RotatedBox footprint_;
};

}  // namespace v2v::runtime
