#include "sim/sdv_selection.h"

#include <algorithm>
#include <cmath>

#include "sim/random.h"

namespace v2v::sim {

std::vector<int> CandidatesAt(const Scene& scene, int frame) {
  const SimTime t = scene.FrameTime(frame);
  const Eigen::Vector2d ego = scene.actors[static_cast<size_t>(scene.recording_actor)].track.PoseAt(t).translation();
  const double r2 = scene.config.sdv.candidate_radius_m * scene.config.sdv.candidate_radius_m;
  std::vector<int> out;
  for (const Actor& a : scene.actors) {
    if (a.parked || a.id == scene.recording_actor) continue;
    if ((a.track.PoseAt(t).translation() - ego).squaredNorm() <= r2) out.push_back(a.id);
  }
  return out;
}

std::vector<int> SelectSdvs(const Scene& scene, int frame, double share, int max_extra) {
  std::vector<int> cands = CandidatesAt(scene, frame);
  Rng rng(HashSeed(scene.seed, {0x5D5ull, static_cast<uint64_t>(frame)}));
  for (size_t i = cands.size(); i > 1; --i) std::swap(cands[i - 1], cands[rng.NextU64() % i]);  // Fisher-Yates
  size_t n = static_cast<size_t>(std::lround(std::clamp(share, 0.0, 1.0) * static_cast<double>(cands.size())));
  if (max_extra >= 0) n = std::min(n, static_cast<size_t>(max_extra));
  cands.resize(n);
  std::sort(cands.begin(), cands.end());
  cands.insert(cands.begin(), scene.recording_actor);
  return cands;
}

std::vector<int> NearestSdvs(const Scene& scene, int frame, int count) {
  std::vector<int> cands = CandidatesAt(scene, frame);
  const SimTime t = scene.FrameTime(frame);
  const Eigen::Vector2d ego = scene.actors[static_cast<size_t>(scene.recording_actor)].track.PoseAt(t).translation();
  auto distance = [&](int a) { return (scene.actors[static_cast<size_t>(a)].track.PoseAt(t).translation() - ego).norm(); };
  std::stable_sort(cands.begin(), cands.end(), [&](int x, int y) { return distance(x) < distance(y); });
  cands.insert(cands.begin(), scene.recording_actor);
  cands.resize(std::min(cands.size(), static_cast<size_t>(std::max(count, 1))));
  return cands;
}

}  // namespace v2v::sim
