#include "sim/scene.h"

#include <limits>

#include "sim/random.h"
#include "sim/traffic.h"

namespace v2v::sim {

RotatedBox Scene::BoxAt(int id, SimTime t) const {
  const Actor& a = actors[static_cast<size_t>(id)];
  const Se2 p = a.track.PoseAt(t);
  return RotatedBox{p.translation(), a.shape.length, a.shape.width, p.heading()};
}

double Scene::SensorHeight(int id) const {
  return actors[static_cast<size_t>(id)].shape.height + config.lidar.mount_above_roof_m;
}

SimDuration Scene::TriggerOffset(int id) const {
  // Each SDV's LiDAR phase is its own, fixed for the snippet.
  const double u = ToUnit(HashSeed(seed, {0x7419ull, static_cast<uint64_t>(id)}));
  return SimDuration::Seconds(u * config.sdv.max_trigger_offset_s);
}

SimTime Scene::SweepStart(int id, int frame) const { return FrameTime(frame) + TriggerOffset(id); }

Scene GenerateScene(const SimConfig& config, uint64_t seed) {
  Scene scene;
  scene.seed = seed;
  scene.config = config;
  Rng city_rng(HashSeed(seed, {1}));
  scene.city = BuildCity(config.city, city_rng);
  Rng traffic_rng(HashSeed(seed, {2}));
  const SimTime record_start = SimTime::FromSeconds(-1.0);
  const SimTime record_end = SimTime::FromSeconds(config.snippet.duration_s + 3.5);
  scene.actors = SimulateTraffic(scene.city, config, record_start, record_end, traffic_rng);

  // The recording vehicle: the moving actor nearest a random point in the inner city, so
  // that it has neighbours on every side.
  Rng pick(HashSeed(seed, {3}));
  const double w = config.city.blocks_x * config.city.block_size_m, h = config.city.blocks_y * config.city.block_size_m;
  const Eigen::Vector2d target(pick.Uniform(0.25, 0.75) * w, pick.Uniform(0.25, 0.75) * h);
  double best = std::numeric_limits<double>::infinity();
  for (const Actor& a : scene.actors) {
    if (a.parked) continue;
    const double d = (a.track.PoseAt(SimTime()).translation() - target).squaredNorm();
    if (d < best) best = d, scene.recording_actor = a.id;
  }
  return scene;
}

}  // namespace v2v::sim
