#include "aggregation/train/fusion_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <tuple>

#include "aggregation/fused_pnp.h"
#include "aggregation/train/fusion_example.h"
#include "core/setting_json.h"
#include "core/stats.h"
#include "perception/targets.h"
#include "sim/dataset.h"
#include "sim/sdv_selection.h"

namespace v2v::aggregation {
namespace {

using Clock = std::chrono::steady_clock;

template <typename F>
double MedianMs(int reps, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto a = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
  }
  return Median(std::move(t));
}

// Medians of f(true) and f(false), alternating which runs first (no first-in-pair bias).
template <typename F>
std::pair<double, double> PairedMedianMs(int reps, F&& f) {
  std::vector<double> a, b;
  for (int i = 0; i < reps; ++i)
    for (bool first : {i % 2 == 0, i % 2 != 0}) {
      const auto t0 = Clock::now();
      f(first);
      (first ? a : b).push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
  return {Median(std::move(a)), Median(std::move(b))};
}

}  // namespace

StatusOr<FusionBenchResult> BenchFusion(const sim::SimConfig& c, const perception::BevGrid& g, const FusionBenchOptions& o) {
  if (o.reps < 1 || o.max_senders < 0) return InvalidArgumentError("reps must be >= 1 and senders >= 0");
  at::set_num_threads(o.threads);
  if (std::getenv("V2V_FLUSH_DENORMAL")) at::globalContext().setFlushDenormal(true);
  V2V_ASSIGN_OR_RETURN(perception::PnpNet single, perception::LoadPnpNet(o.backbone_weights, g, 64));
  V2V_ASSIGN_OR_RETURN(FusedPnp fused, LoadFusedPnp(o.fusion_weights, g));
  FusedPnp other{nullptr};
  if (!o.compare_weights.empty()) {
    V2V_ASSIGN_OR_RETURN(other, LoadFusedPnp(o.compare_weights, g));
  }
  torch::NoGradGuard ng;
  // Real z of a busy test frame: the first one with max_senders senders (or the most found).
  const sim::SplitRange& range = sim::SplitSeeds(c.dataset, sim::Split::kTest);
  std::vector<torch::Tensor> z;
  std::vector<Se2> T;
  for (int si = 0; si < std::min(range.count, 10) && static_cast<int>(z.size()) < o.max_senders + 1; ++si) {
    const sim::Scene scene = sim::GenerateScene(c, range.first_seed + static_cast<uint64_t>(si));
    const int frame = 105;
    const std::vector<int> sdvs = sim::SelectSdvs(scene, frame, 1.0, o.max_senders);
    if (static_cast<int>(sdvs.size()) <= static_cast<int>(z.size())) continue;
    const sim::RayCaster caster(scene);
    std::vector<int> senders(sdvs.begin() + 1, sdvs.end());
    const FusionExample ex = BuildFusionExample(g, scene, caster, sdvs[0], frame, senders, {}, 2);
    z.clear();
    T.clear();
    auto backbone = [&](const VehicleSweeps& v) {
      const std::vector<float> b = VoxelizeOwn(g, v);
      return V2VNetBackbone(fused, single)->forward(torch::from_blob(const_cast<float*>(b.data()), {1, g.Channels(), g.Rows(), g.Cols()})).clone();
    };
    z.push_back(backbone(ex.receiver));
    for (const VehicleSweeps& s : ex.senders) {
      z.push_back(backbone(s));
      T.push_back(RelativePose(ex.receiver.pose, s.pose));
    }
  }
  at::set_num_threads(o.threads);
  FusionBenchResult r;
  r.rounds = fused->v2vnet->config.rounds;
  r.model_full_graph = fused->v2vnet->config.full_graph;
  auto decode = [&](const perception::HeadOutput& out) {
    const torch::Tensor s = torch::sigmoid(out.score_logits).contiguous(), b = out.box.contiguous(), f = out.forecast.contiguous();
    return perception::Decode(g, s.data_ptr<float>(), b.data_ptr<float>(), f.data_ptr<float>());
  };
  perception::HeadOutput own;
  r.ms_nofusion_output_network = MedianMs(o.reps, [&] { own = single->head->forward(z[0]); });
  r.ms_nofusion_decode = MedianMs(o.reps, [&] { decode(own); });
  for (int n = 0; n < static_cast<int>(z.size()); ++n) {
    std::vector<SenderInput> in;
    for (int i = 0; i < n; ++i) in.push_back({z[static_cast<size_t>(i) + 1], 0.05, T[static_cast<size_t>(i)]});
    FusionBenchRow row;
    row.senders = n;
    torch::Tensor zk;
    // Messages on each overlap's box (the default) vs on the whole map, same weights.
    std::tie(row.ms_aggregation, row.ms_aggregation_whole_map) = PairedMedianMs(o.reps, [&](bool crop) {
      fused->v2vnet->crop_to_overlap = crop;
      zk = fused->v2vnet->forward(z[0], in);
    });
    fused->v2vnet->crop_to_overlap = true;
    if (other) {
      // Another model against this one in the same process, alternating: the only
      // comparison this host's timing noise (±20-30 % between runs) allows.
      std::tie(row.ms_aggregation_paired, row.ms_aggregation_compare) =
          PairedMedianMs(o.reps, [&](bool mine) { (mine ? fused : other)->v2vnet->forward(z[0], in); });
    }
    perception::HeadOutput out;
    row.ms_output_network = MedianMs(o.reps, [&] { out = fused->head->forward(zk); });
    row.ms_decode = MedianMs(o.reps, [&] { decode(out); });
    if (o.full_graph) {
      const bool was = fused->v2vnet->config.full_graph;
      fused->v2vnet->config.full_graph = !was;
      row.ms_full_graph_aggregation = MedianMs(std::max(1, o.reps / 3), [&] { fused->v2vnet->forward(z[0], in); });
      fused->v2vnet->config.full_graph = was;
      if (was) std::swap(row.ms_aggregation, row.ms_full_graph_aggregation);
    }
    r.rows.push_back(row);
  }
  return r;
}

std::vector<Setting> FusionBenchSettings(FusionBenchOptions& o) {
  return {
      Setting("backbone_weights", "--backbone", "single-vehicle model.pt", &o.backbone_weights),
      Setting("fusion_weights", "--fusion-weights", "V2VNet model.pt", &o.fusion_weights),
      Setting("threads", "--threads", "torch threads", &o.threads).Range(1, 64),
      Setting("reps", "--reps", "repetitions per measurement (median reported)", &o.reps).Range(1, 1000),
      Setting("max_senders", nullptr, "senders of the largest row (rows 0..this)", &o.max_senders).Range(0, 15),
      Setting("full_graph", "--full-graph", "also time the full graph (every node updated) with the same weights", &o.full_graph),
      Setting("compare_weights", "--compare-weights",
              "also time the aggregation with this V2VNet model.pt against --fusion-weights, alternating in the same process",
              &o.compare_weights),
  };
}

BenchReport ReportFusionBench(const FusionBenchResult& r, const FusionBenchOptions& o) {
  nlohmann::json j;
  FusionBenchOptions settings_of = o;  // the settings bind mutable fields
  j["options"] = SettingsToJson(FusionBenchSettings(settings_of));
  j["threads"] = o.threads;
  j["reps"] = o.reps;
  j["rounds"] = r.rounds;
  j["model_full_graph"] = r.model_full_graph;
  j["nofusion"] = {{"ms_output_network", r.ms_nofusion_output_network}, {"ms_decode", r.ms_nofusion_decode}};
  const bool compare = !o.compare_weights.empty();
  if (compare) j["compare_weights"] = o.compare_weights;
  std::string t;
  char buf[512];
  std::snprintf(buf, sizeof buf, "No Fusion: output network %.1f ms, decode %.1f ms (%d thread(s), median of %d)\n",
                r.ms_nofusion_output_network, r.ms_nofusion_decode, o.threads, o.reps);
  t += buf;
  t += "| senders | aggregation ms | output network ms | decode ms | total ms | vs No Fusion | aggregation, messages on the whole map ms |";
  t += std::string(o.full_graph ? " full-graph aggregation ms |" : "") + (compare ? " aggregation paired: these / --compare-weights ms |" : "");
  t += "\n|---|---|---|---|---|---|---|" + std::string(o.full_graph ? "---|" : "") + (compare ? "---|" : "") + "\n";
  const double base = std::max(r.ms_nofusion_output_network + r.ms_nofusion_decode, 1e-9);
  for (const FusionBenchRow& row : r.rows) {
    const double total = row.ms_aggregation + row.ms_output_network + row.ms_decode;
    std::snprintf(buf, sizeof buf, "| %d | %.1f | %.1f | %.1f | %.1f | %.2fx | %.1f |", row.senders, row.ms_aggregation,
                  row.ms_output_network, row.ms_decode, total, total / base, row.ms_aggregation_whole_map);
    t += buf;
    if (o.full_graph) {
      std::snprintf(buf, sizeof buf, " %.1f |", row.ms_full_graph_aggregation);
      t += buf;
    }
    if (compare) {
      std::snprintf(buf, sizeof buf, " %.1f / %.1f |", row.ms_aggregation_paired, row.ms_aggregation_compare);
      t += buf;
    }
    t += "\n";
    nlohmann::json jr{{"senders", row.senders}, {"ms_aggregation", row.ms_aggregation}, {"ms_output_network", row.ms_output_network},
                      {"ms_decode", row.ms_decode}, {"ms_total", total}, {"ms_aggregation_whole_map", row.ms_aggregation_whole_map},
                      {"ratio_vs_nofusion", total / base}, {"ms_full_graph_aggregation", row.ms_full_graph_aggregation}};
    if (compare) {
      jr["ms_aggregation_paired"] = row.ms_aggregation_paired;
      jr["ms_aggregation_compare"] = row.ms_aggregation_compare;
    }
    j["rows"].push_back(jr);
  }
  return {j.dump(1), t};
}

}  // namespace v2v::aggregation
