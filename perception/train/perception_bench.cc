#include "perception/train/perception_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/setting_json.h"
#include "core/stats.h"
#include "perception/pnp_net.h"
#include "perception/train/sample_builder.h"
#include "sim/dataset.h"
#include "sim/lidar.h"
#include "sim/scene.h"

namespace v2v::perception {
namespace {

template <typename F>
double TimeMs(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

StatusOr<PerceptionBenchResult> BenchPerception(const sim::SimConfig& c, const BevGrid& g, const PerceptionBenchOptions& o) {
  at::set_num_threads(o.threads);
  V2V_ASSIGN_OR_RETURN(PnpNet net, LoadPnpNet(o.weights, g, 64));
  torch::NoGradGuard no_grad;
  PerceptionBenchResult r;
  r.reps = o.reps;
  r.threads = o.threads;
  std::vector<double> vox, dense, sparse, l1_dense, l1_sparse, head, decode;
  double nonzero = 0, cells = 0;
  const sim::SplitRange& range = sim::SplitSeeds(c.dataset, sim::Split::kTest);
  for (int i = 0; i < std::min(o.frames, range.count); ++i) {
    const sim::Scene scene = sim::GenerateScene(c, range.first_seed + static_cast<uint64_t>(i));
    const sim::RayCaster caster(scene);
    const int frame = std::min(scene.NumFrames() - 1, c.dataset.first_frame + 50);
    const BevSample s = BuildSample(g, scene, caster, scene.recording_actor, frame, o.threads);
    const torch::Tensor x = torch::from_blob(const_cast<float*>(s.bev.data()), {1, g.Channels(), g.Rows(), g.Cols()});
    nonzero += static_cast<double>((x != 0).sum().item<int64_t>());
    cells += static_cast<double>(x.numel());
    // The voxeliser on this frame's 5 sweeps (ray casting is the simulator's cost, not timed).
    std::vector<std::vector<BevPoint>> pts(static_cast<size_t>(g.past_sweeps));
    std::vector<SweepView> views;
    for (int t = 0; t < g.past_sweeps; ++t) {
      const sim::LidarSweep sw = caster.CastFrame(scene.recording_actor, frame - t, o.threads);
      for (const auto& p : sw.points) pts[static_cast<size_t>(t)].push_back({p.x, p.y, p.z, p.intensity});
      views.push_back({pts[static_cast<size_t>(t)].data(), pts[static_cast<size_t>(t)].size(), Se2()});
    }
    std::vector<float> buf(s.bev.size());
    torch::Tensor z_dense, z_sparse;
    auto run_backbone = [&](bool use_sparse) {
      net->backbone->sparse_first_layer = use_sparse;
      torch::Tensor z;
      const double ms = TimeMs([&] { z = net->backbone->forward(x).contiguous(); });
      (use_sparse ? sparse : dense).push_back(ms);
      (use_sparse ? z_sparse : z_dense) = z;
      net->backbone->sparse_first_layer = true;
    };
    auto run_first_layer = [&](bool use_sparse) {
      net->backbone->sparse_first_layer = use_sparse;
      (use_sparse ? l1_sparse : l1_dense).push_back(TimeMs([&] { net->backbone->first_layer(x); }));
      net->backbone->sparse_first_layer = true;
    };
    run_backbone(false);  // warm-up both paths
    run_backbone(true);
    dense.pop_back();
    sparse.pop_back();
    for (int k = 0; k < o.reps; ++k) {
      vox.push_back(TimeMs([&] { Voxelize(g, views, buf.data()); }));
      const bool sparse_first = (i * o.reps + k) % 2 == 0;  // alternate the order: no first-in-pair bias
      run_backbone(sparse_first);
      run_backbone(!sparse_first);
      run_first_layer(sparse_first);
      run_first_layer(!sparse_first);
      HeadOutput out;
      head.push_back(TimeMs([&] { out = net->head->forward(z_sparse); }));
      const torch::Tensor score = torch::sigmoid(out.score_logits).contiguous();
      const torch::Tensor box = out.box.contiguous(), fc = out.forecast.contiguous();
      decode.push_back(TimeMs([&] { Decode(g, score.data_ptr<float>(), box.data_ptr<float>(), fc.data_ptr<float>()); }));
    }
    r.max_abs_z_difference = std::max(r.max_abs_z_difference, (z_sparse - z_dense).abs().max().item<double>());
    ++r.frames;
  }
  r.input_density = cells > 0 ? nonzero / cells : 0.0;
  r.ms_voxelize = Median(vox);
  r.ms_backbone_dense = Median(dense);
  r.ms_backbone_sparse = Median(sparse);
  r.ms_first_layer_dense = Median(l1_dense);
  r.ms_first_layer_sparse = Median(l1_sparse);
  r.ms_head = Median(head);
  r.ms_decode = Median(decode);
  return r;
}

std::vector<Setting> PerceptionBenchSettings(PerceptionBenchOptions& o) {
  return {
      Setting("weights", "--weights", "single-vehicle model.pt", &o.weights),
      Setting("frames", "--frames", "real test-split frames (one per snippet)", &o.frames).Range(1, 1000),
      Setting("reps", "--reps", "timed repetitions per frame and variant (median reported)", &o.reps).Range(1, 1000),
      Setting("threads", "--threads", "torch threads", &o.threads).Range(1, 64),
  };
}

BenchReport ReportPerceptionBench(const PerceptionBenchResult& r, const PerceptionBenchOptions& o) {
  const double total = r.ms_voxelize + r.ms_backbone_sparse + r.ms_head + r.ms_decode;
  const double ratio = r.ms_backbone_sparse / std::max(1e-9, r.ms_backbone_dense);
  char b[1024];
  std::snprintf(b, sizeof b,
                "%d frames x %d reps, %d thread(s), BEV input %.2f %% non-zero; medians in ms\n"
                "| stage | ms |\n|---|---|\n| voxelise | %.2f |\n| backbone (sparse first layer) | %.2f |\n"
                "| output network | %.2f |\n| decode + NMS | %.2f |\n| **inference** | **%.2f** |\n"
                "backbone dense %.2f ms vs sparse first layer %.2f ms (ratio %.2f); first layer alone %.2f vs %.2f ms; "
                "max |z difference| %.2g\n",
                r.frames, r.reps, r.threads, 100 * r.input_density, r.ms_voxelize, r.ms_backbone_sparse, r.ms_head, r.ms_decode, total,
                r.ms_backbone_dense, r.ms_backbone_sparse, ratio, r.ms_first_layer_dense, r.ms_first_layer_sparse, r.max_abs_z_difference);
  PerceptionBenchOptions settings_of = o;  // the settings bind mutable fields
  const nlohmann::json j{{"frames", r.frames}, {"reps", r.reps}, {"threads", r.threads}, {"weights", o.weights},
                         {"options", SettingsToJson(PerceptionBenchSettings(settings_of))},
                         {"input_density", r.input_density},
                         {"ms", {{"voxelize", r.ms_voxelize}, {"backbone", r.ms_backbone_sparse}, {"output_network", r.ms_head},
                                 {"decode", r.ms_decode}, {"inference", total}}},
                         {"backbone_dense_vs_sparse",
                          {{"ms_dense", r.ms_backbone_dense}, {"ms_sparse", r.ms_backbone_sparse}, {"ratio_sparse_over_dense", ratio},
                           {"ms_first_layer_dense", r.ms_first_layer_dense}, {"ms_first_layer_sparse", r.ms_first_layer_sparse},
                           {"max_abs_z_difference", r.max_abs_z_difference}}}};
  return {j.dump(1), b};
}

}  // namespace v2v::perception
