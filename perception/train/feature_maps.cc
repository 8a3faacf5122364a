#include "perception/train/feature_maps.h"

#include "perception/pnp_net.h"
#include "perception/train/sample_builder.h"
#include "sim/lidar.h"
#include "sim/scene.h"

namespace v2v::perception {

StatusOr<std::vector<FrameFeatures>> ComputeFeatureMaps(const sim::SimConfig& c, const BevGrid& g, const std::string& weights,
                                                        sim::Split split, int snippets, int stride, int threads,
                                                        const std::function<void(int, int)>& progress) {
  at::set_num_threads(threads);
  V2V_ASSIGN_OR_RETURN(PnpNet net, LoadPnpNet(weights, g, 64));
  torch::NoGradGuard no_grad;
  const sim::SplitRange& range = sim::SplitSeeds(c.dataset, split);
  const int n = std::min(snippets, range.count);
  const int per = (c.NumFrames() - c.dataset.first_frame + stride - 1) / stride;
  std::vector<FrameFeatures> out;
  for (int i = 0; i < n; ++i) {
    const sim::Scene scene = sim::GenerateScene(c, range.first_seed + static_cast<uint64_t>(i));
    const sim::RayCaster caster(scene);
    for (int frame = c.dataset.first_frame; frame < scene.NumFrames(); frame += stride) {
      const BevSample s = BuildSample(g, scene, caster, scene.recording_actor, frame, threads);
      const torch::Tensor x = torch::from_blob(const_cast<float*>(s.bev.data()), {1, g.Channels(), g.Rows(), g.Cols()});
      const torch::Tensor z = net->backbone->forward(x).contiguous();
      FrameFeatures f;
      f.snippet = scene.seed;
      f.frame = frame;
      f.z = {static_cast<int>(z.size(1)), static_cast<int>(z.size(2)), static_cast<int>(z.size(3)),
             std::vector<float>(z.data_ptr<float>(), z.data_ptr<float>() + z.numel())};
      const sim::LidarSweep sweep = caster.CastFrame(scene.recording_actor, frame, threads);
      for (const auto& p : sweep.points) f.sweep.push_back({p.x, p.y, p.z, p.intensity});
      out.push_back(std::move(f));
      if (progress) progress(static_cast<int>(out.size()), n * per);
    }
  }
  return out;
}

}  // namespace v2v::perception
