#include "sim/dataset_stats.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/stats.h"
#include "sim/labels.h"
#include "sim/lidar.h"
#include "sim/scene.h"
#include "sim/sdv_selection.h"

namespace v2v::sim {

std::vector<Setting> DatasetStatsSettings(DatasetStatsOptions& o) {
  return {
      Setting("snippets", "--snippets", "snippets to sample", &o.snippets).Range(1, 1e6),
      Setting("samples_per_snippet", "--samples", "frames per snippet", &o.samples_per_snippet).Range(1, 250),
      Setting("threads", "--threads", "ray-casting threads", &o.threads).Range(1, 64),
  };
}

int VisibilityBin(int points) { return points <= 0 ? 0 : (points <= 6 ? 1 : (points <= 20 ? 2 : 3)); }
const char* VisibilityBinName(int bin) {
  static const char* kNames[] = {"0", "1-6", "7-20", ">20"};
  return kNames[std::clamp(bin, 0, kNumVisibilityBins - 1)];
}

DatasetStats ComputeDatasetStats(const SimConfig& config, const DatasetStatsOptions& o,
                                 const std::function<void(int, int)>& progress) {
  DatasetStats st;
  const SplitRange& range = SplitSeeds(config.dataset, o.split);
  const int n = std::min(o.snippets, range.count);
  std::vector<int> cand_counts, ego_points;
  int zero_ego = 0, zero_any = 0;
  const int total_steps = n * o.samples_per_snippet;
  for (int i = 0; i < n; ++i) {
    const Scene scene = GenerateScene(config, range.first_seed + static_cast<uint64_t>(i));
    const RayCaster caster(scene);
    const int frames = scene.NumFrames() - config.dataset.first_frame;
    for (int k = 0; k < o.samples_per_snippet; ++k) {
      const int frame = config.dataset.first_frame + frames * (2 * k + 1) / (2 * o.samples_per_snippet);
      const std::vector<int> sdvs = SelectSdvs(scene, frame, 1.0);
      cand_counts.push_back(static_cast<int>(sdvs.size()) - 1);
      FrameLabels labels = LabelFrame(scene, frame, scene.recording_actor, sdvs);
      std::vector<std::vector<int>> counts;
      for (int id : sdvs) counts.push_back(PointsPerActor(caster.CastFrame(id, frame, o.threads), scene.actors.size()));
      AttachVisibility(labels, counts);
      for (const ObjectLabel& ob : labels.objects) {
        if (ob.is_sdv) continue;
        ++st.objects;
        ego_points.push_back(ob.points_ego);
        ++st.bins_ego[static_cast<size_t>(VisibilityBin(ob.points_ego))];
        ++st.bins_any[static_cast<size_t>(VisibilityBin(ob.points_any))];
        zero_ego += ob.points_ego == 0;
        zero_any += ob.points_any == 0;
      }
      ++st.samples;
      if (progress) progress(i * o.samples_per_snippet + k + 1, total_steps);
    }
    ++st.snippets;
  }
  if (!cand_counts.empty()) {
    double sum = 0, sq = 0;
    for (int c : cand_counts) sum += c, sq += static_cast<double>(c) * c;
    st.candidates_mean = sum / static_cast<double>(cand_counts.size());
    st.candidates_variance = sq / static_cast<double>(cand_counts.size()) - st.candidates_mean * st.candidates_mean;
    st.candidates_max = *std::max_element(cand_counts.begin(), cand_counts.end());
  }
  if (!ego_points.empty()) {
    double sum = 0;
    for (int p : ego_points) sum += p;
    st.points_per_object_ego_mean = sum / static_cast<double>(ego_points.size());
    st.points_per_object_ego_median = Median(std::vector<double>(ego_points.begin(), ego_points.end()));
    st.share_zero_ego = static_cast<double>(zero_ego) / st.objects;
    st.share_zero_any = static_cast<double>(zero_any) / st.objects;
  }
  return st;
}

std::string DatasetStatsToJson(const DatasetStats& s) {
  nlohmann::json j;
  j["snippets"] = s.snippets;
  j["samples"] = s.samples;
  j["candidates"] = {{"mean", s.candidates_mean}, {"variance", s.candidates_variance}, {"max", s.candidates_max}};
  j["objects"] = s.objects;
  j["points_per_object_ego"] = {{"mean", s.points_per_object_ego_mean}, {"median", s.points_per_object_ego_median}};
  nlohmann::json bins_ego, bins_any;
  for (int b = 0; b < kNumVisibilityBins; ++b) {
    bins_ego[VisibilityBinName(b)] = s.bins_ego[static_cast<size_t>(b)];
    bins_any[VisibilityBinName(b)] = s.bins_any[static_cast<size_t>(b)];
  }
  j["objects_by_points_ego"] = bins_ego;
  j["objects_by_points_any_sdv"] = bins_any;
  j["share_zero_points_ego"] = s.share_zero_ego;
  j["share_zero_points_any_sdv"] = s.share_zero_any;
  return j.dump(2);
}

std::string DatasetStatsTable(const DatasetStats& s) {
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof(line), "samples %d (snippets %d), scored objects %d\n", s.samples, s.snippets, s.objects);
  o << line;
  std::snprintf(line, sizeof(line), "SDV candidates per sample: mean %.2f  max %d  variance %.2f\n", s.candidates_mean,
                s.candidates_max, s.candidates_variance);
  o << line;
  std::snprintf(line, sizeof(line), "LiDAR points per object (ego): mean %.1f  median %.0f\n",
                s.points_per_object_ego_mean, s.points_per_object_ego_median);
  o << line;
  o << "objects by points   |   ego   | any SDV\n";
  for (int b = 0; b < kNumVisibilityBins; ++b) {
    const double d = std::max(1, s.objects);
    std::snprintf(line, sizeof(line), "  %-17s | %5.1f %% | %5.1f %%\n", VisibilityBinName(b),
                  100.0 * s.bins_ego[static_cast<size_t>(b)] / d, 100.0 * s.bins_any[static_cast<size_t>(b)] / d);
    o << line;
  }
  std::snprintf(line, sizeof(line), "share with 0 points: ego %.1f %%, any SDV %.1f %%\n", 100.0 * s.share_zero_ego,
                100.0 * s.share_zero_any);
  o << line;
  return o.str();
}

}  // namespace v2v::sim
