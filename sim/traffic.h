// Traffic: moving vehicles that follow lanes with the Intelligent Driver Model (IDM),
// stop at signalised intersections and turn, plus vehicles parked along the curbs.
//
// Collision-free by construction, so ground truth never overlaps (TCR of ground truth is
// 0): vehicles in a lane follow their leader with IDM; an intersection is entered only
// when the approach has green, no vehicle holds a connector whose swept footprint
// conflicts (precomputed per connector pair and vehicle size), and the exit lane has room.
// Lane k turns into lane k, inner lanes go straight or left, outer lanes straight or right,
// trucks and buses keep to the outer lane. Speeds are limited on arcs by lateral
// acceleration. Deterministic given the Rng state.
#pragma once

#include <vector>

#include "sim/city.h"
#include "sim/scene.h"

namespace v2v::sim {

struct TrafficStats {
  int moving = 0;
  int parked = 0;
  int forced_stops = 0;  // a vehicle reached a stop line it could not pass (should stay 0)
};

// Simulates traffic on `city` and returns all actors with tracks sampled every 50 ms over
// [record_start, record_end]; moving actors come first, then parked ones; actor ids are
// their indices.
std::vector<Actor> SimulateTraffic(const City& city, const SimConfig& config, SimTime record_start,
                                   SimTime record_end, Rng& rng, TrafficStats* stats = nullptr);

}  // namespace v2v::sim
