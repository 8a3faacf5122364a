// SDV selection, as in the paper's V2V-Sim: the candidates of a frame are the moving
// (non-parked) vehicles within `candidate_radius_m` (70 m) of the recording vehicle; a
// share of them is chosen to be SDVs that talk to each other.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/scene.h"

namespace v2v::sim {

// Moving actors other than the recording vehicle whose centre lies within the candidate
// radius of it at frame `frame`, sorted by actor id.
std::vector<int> CandidatesAt(const Scene& scene, int frame);

// The SDVs of a sample: the recording vehicle first, then round(share * candidates)
// candidates (at most max_extra; -1 = no cap) chosen by a seeded shuffle, sorted by id.
std::vector<int> SelectSdvs(const Scene& scene, int frame, double share, int max_extra = -1);

// A fleet's SDVs (`v2v fleet --sdvs`): the recording vehicle first, then its candidates at
// `frame` by distance, nearest first, `count` vehicles in all (fewer if fewer are in range).
std::vector<int> NearestSdvs(const Scene& scene, int frame, int count);

}  // namespace v2v::sim
