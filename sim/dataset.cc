#include "sim/dataset.h"

#include <nlohmann/json.hpp>

#include "sim/labels.h"
#include "sim/scene.h"
#include "sim/sdv_selection.h"

namespace v2v::sim {

const char* SplitName(Split s) {
  switch (s) {
    case Split::kTrain: return "train";
    case Split::kVal: return "val";
    case Split::kTest: return "test";
    case Split::kTest2: return "test2";
  }
  return "?";
}

StatusOr<Split> ParseSplit(const std::string& name) {
  if (name == "train") return Split::kTrain;
  if (name == "val") return Split::kVal;
  if (name == "test") return Split::kTest;
  if (name == "test2") return Split::kTest2;
  return InvalidArgumentError("unknown split '" + name + "' (expected train, val, test or test2)");
}

const SplitRange& SplitSeeds(const DatasetOptions& o, Split split) {
  switch (split) {
    case Split::kTrain: return o.train;
    case Split::kVal: return o.val;
    case Split::kTest: return o.test;
    case Split::kTest2: return o.test2;
  }
  return o.test;
}

DatasetIndex BuildIndex(const SimConfig& config, Split split, int max_snippets,
                        const std::function<void(int, int)>& progress) {
  DatasetIndex index;
  index.split = split;
  const SplitRange& range = SplitSeeds(config.dataset, split);
  const int n = max_snippets < 0 ? range.count : std::min(range.count, max_snippets);
  for (int i = 0; i < n; ++i) {
    const Scene scene = GenerateScene(config, range.first_seed + static_cast<uint64_t>(i));
    for (int f = config.dataset.first_frame; f < scene.NumFrames(); f += config.dataset.frame_stride) {
      Sample s;
      s.seed = scene.seed;
      s.frame = f;
      s.ego = scene.recording_actor;
      s.candidates = CandidatesAt(scene, f);
      std::vector<int> sdvs = s.candidates;
      sdvs.insert(sdvs.begin(), s.ego);
      s.objects_in_region = static_cast<int>(LabelFrame(scene, f, s.ego, sdvs).objects.size());
      index.samples.push_back(std::move(s));
    }
    ++index.snippets;
    if (progress) progress(i + 1, n);
  }
  return index;
}

std::string IndexToJson(const DatasetIndex& index) {
  using nlohmann::json;
  json j;
  j["split"] = SplitName(index.split);
  j["snippets"] = index.snippets;
  json samples = json::array();
  for (const Sample& s : index.samples) {
    samples.push_back({{"seed", s.seed}, {"frame", s.frame}, {"ego", s.ego}, {"candidates", s.candidates},
                       {"objects_in_region", s.objects_in_region}});
  }
  j["samples"] = samples;
  return j.dump(1);
}

}  // namespace v2v::sim
