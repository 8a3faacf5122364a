#include "sim/sim_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "core/setting_json.h"
#include "sim/dataset.h"
#include "sim/lidar.h"
#include "sim/scene.h"

namespace v2v::sim {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

}  // namespace

std::vector<Setting> SimBenchSettings(SimBenchOptions& o) {
  return {
      Setting("sweeps", "--sweeps", "sweeps to time per thread count", &o.sweeps).Range(1, 10000),
      Setting("snippets", "--snippets", "snippets to index", &o.snippets).Range(1, 100000),
  };
}

StatusOr<nlohmann::json> RunSimBench(const SimConfig& config, const SimBenchOptions& o) {
  if (o.sweeps < 1 || o.snippets < 1) return InvalidArgumentError("sim bench: sweeps and snippets must be >= 1");
  auto progress = [&](const std::string& stage, int done, int total) {
    if (o.progress) o.progress(stage, done, total);
  };
  nlohmann::json j;
  SimBenchOptions settings_of = o;  // the settings bind mutable fields
  j["options"] = SettingsToJson(SimBenchSettings(settings_of));
  SimConfig dense = config;
  dense.traffic.vehicles_per_km_lane *= 2.0;
  const Scene scene = GenerateScene(dense, config.dataset.test.first_seed);
  const RayCaster caster(scene);
  int near_actors = 0;
  const Eigen::Vector2d ego = scene.actors[static_cast<size_t>(scene.recording_actor)].track.PoseAt(SimTime()).translation();
  for (const Actor& a : scene.actors) near_actors += (a.track.PoseAt(SimTime()).translation() - ego).norm() < 100;
  j["dense_scene"] = {{"seed", scene.seed}, {"actors", scene.actors.size()}, {"actors_within_100m", near_actors},
                      {"buildings", scene.city.buildings.size()}, {"vehicles_per_km_lane", dense.traffic.vehicles_per_km_lane}};
  for (int threads : {1, 2}) {
    const std::string stage = "ray casting, " + std::to_string(threads) + " thread(s)";
    int64_t rays = 0, points = 0;
    caster.CastFrame(scene.recording_actor, 0, threads);  // warm-up
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < o.sweeps; ++i) {
      const LidarSweep s = caster.CastFrame(scene.recording_actor, 5 + i * 10 % 240, threads);
      rays += s.rays;
      points += static_cast<int64_t>(s.points.size());
      progress(stage, i + 1, o.sweeps);
    }
    const double sec = SecondsSince(t0);
    j["raycast_threads_" + std::to_string(threads)] = {
        {"sweeps", o.sweeps}, {"rays_per_sweep", rays / o.sweeps}, {"points_per_sweep", points / o.sweeps},
        {"ms_per_sweep", 1e3 * sec / o.sweeps}, {"mrays_per_s", static_cast<double>(rays) / sec / 1e6}};
  }
  SimConfig c = config;
  c.dataset.train.count = std::max(c.dataset.train.count, o.snippets);
  const std::string stage = "index of " + std::to_string(o.snippets) + " snippets";
  const auto t0 = std::chrono::steady_clock::now();
  const DatasetIndex index = BuildIndex(c, Split::kTrain, o.snippets, [&](int done, int) { progress(stage, done, o.snippets); });
  j["index"] = {{"snippets", index.snippets}, {"samples", index.samples.size()}, {"seconds", SecondsSince(t0)}};
  return j;
}

std::string SimBenchTable(const nlohmann::json& j) {
  const auto num = [](const nlohmann::json& v, const char* a, const char* b) {
    return v.contains(a) && v[a].contains(b) && v[a][b].is_number() ? v[a][b].get<double>() : 0.0;
  };
  char t[1024];
  std::snprintf(t, sizeof t,
                "| measure (v2v bench sim) | value | target |\n|---|---|---|\n"
                "| ray casting, 1 core | %.1f M rays/s | >= 3 (goal 10) |\n"
                "| 64x2048 sweep, dense scene, 1 thread | %.1f ms | <= 50 ms |\n"
                "| 64x2048 sweep, dense scene, 2 threads | %.1f ms | |\n"
                "| label/track index, %.0f snippets | %.1f s | <= 60 s |\n"
                "dense scene: %.0f actors within 100 m of the ego; %.0f points per sweep\n",
                num(j, "raycast_threads_1", "mrays_per_s"), num(j, "raycast_threads_1", "ms_per_sweep"),
                num(j, "raycast_threads_2", "ms_per_sweep"), num(j, "index", "snippets"), num(j, "index", "seconds"),
                num(j, "dense_scene", "actors_within_100m"), num(j, "raycast_threads_1", "points_per_sweep"));
  return t;
}

}  // namespace v2v::sim
