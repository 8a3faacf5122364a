#include "perception/train/sample_builder.h"

#include "sim/labels.h"

namespace v2v::perception {

BevSample BuildSample(const BevGrid& grid, const sim::Scene& scene, const sim::RayCaster& caster, int sdv, int frame,
                      int threads) {
  BevSample s;
  std::vector<std::vector<BevPoint>> points(static_cast<size_t>(grid.past_sweeps));
  std::vector<SweepView> views;
  Se2 current;
  std::vector<int> counts;
  for (int t = 0; t < grid.past_sweeps; ++t) {
    const int f = std::max(0, frame - t);
    const sim::LidarSweep sweep = caster.CastFrame(sdv, f, threads);
    auto& pts = points[static_cast<size_t>(t)];
    pts.reserve(sweep.points.size());
    for (const sim::LidarPoint& p : sweep.points) pts.push_back({p.x, p.y, p.z, p.intensity});
    const Se2 pose = sweep.pose.ToSe2();
    if (t == 0) {
      current = pose;
      counts = sim::PointsPerActor(sweep, scene.actors.size());
    }
    views.push_back({pts.data(), pts.size(), current.inverse() * pose});
  }
  s.bev.resize(static_cast<size_t>(grid.Channels()) * grid.Rows() * grid.Cols());
  Voxelize(grid, views, s.bev.data());
  const sim::FrameLabels labels = sim::LabelFrame(scene, frame, sdv, {sdv});
  for (const sim::ObjectLabel& o : labels.objects) {
    s.objects.push_back({o.box, o.future});
    s.actor_ids.push_back(o.actor);
    s.points.push_back(counts[static_cast<size_t>(o.actor)]);
  }
  return s;
}

}  // namespace v2v::perception
