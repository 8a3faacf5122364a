// Scene: one V2V-Sim snippet — a city, its traffic and every actor's ground-truth track —
// generated deterministically from a seed (same seed and config => same scene, bit for bit).
//
// Actors are vehicles: moving ones driven by the traffic model and parked ones along the
// curbs. One moving actor is the recording vehicle (the snippet's ego); the SDV candidates
// of a frame are the moving actors within 70 m of it (sdv_selection.h). Frame k is at sim
// time k / frame_rate; tracks extend 1 s before frame 0 and 3.5 s after the last frame.
#pragma once

#include <cstdint>
#include <vector>

#include "core/rotated_box.h"
#include "core/sim_time.h"
#include "sim/city.h"
#include "sim/sim_config.h"
#include "sim/track.h"
#include "sim/vehicle_shape.h"

namespace v2v::sim {

struct Actor {
  int id = 0;
  bool parked = false;
  VehicleShape shape;
  ActorTrack track;
};

struct Scene {
  uint64_t seed = 0;
  SimConfig config;
  City city;
  std::vector<Actor> actors;  // actors[i].id == i
  int recording_actor = 0;

  SimTime FrameTime(int frame) const {
    return SimTime::FromNanoseconds(static_cast<int64_t>(frame) * 1'000'000'000LL / config.snippet.frame_rate_hz);
  }
  int NumFrames() const { return config.NumFrames(); }
  // Overall ground-truth box of actor `id` at time t, in the world frame.
  RotatedBox BoxAt(int id, SimTime t) const;
  // Height of actor `id`'s LiDAR above the ground (it sits on the roof).
  double SensorHeight(int id) const;
  // Sweep start of SDV `id` for frame k: the frame time plus its own trigger offset.
  SimTime SweepStart(int id, int frame) const;
  SimDuration TriggerOffset(int id) const;
};

// Generates the scene for `seed`. `config` must be valid (Validate()).
Scene GenerateScene(const SimConfig& config, uint64_t seed);

}  // namespace v2v::sim
