#include "perception/train/nofusion_report.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace v2v::perception {

std::string NoFusionEvalSummary(const EvalResult& r, const EvalOptions& o) {
  std::string s = "No Fusion on " + std::string(sim::SplitName(o.split)) + " (" + std::to_string(r.frames) +
                  " frames), all objects in the region:\n" + MetricsTable(r.all);
  char b[512];
  std::snprintf(b, sizeof b, "objects with > 20 LiDAR points: AP@0.5 %.1f, AP@0.7 %.1f\n", 100 * r.seen_20.ap50.ap, 100 * r.seen_20.ap70.ap);
  s += b;
  std::snprintf(b, sizeof b, "per frame: voxelise %.2f ms, backbone %.2f ms, output network %.2f ms, decode %.2f ms (%d threads)\n",
                r.ms_voxelize, r.ms_backbone, r.ms_head, r.ms_decode, o.threads);
  s += b;
  if (o.codec != "none") {
    std::snprintf(b, sizeof b, "codec %s: %.0f bytes per message (ratio %.0fx vs float32 z), encode %.2f ms, decode %.2f ms\n",
                  o.codec.c_str(), r.bytes_per_message, 64.0 * 100 * 40 * 4 / std::max(1.0, r.bytes_per_message), r.ms_codec_encode,
                  r.ms_codec_decode);
    s += b;
  }
  return s;
}

std::string NoFusionEvalJson(const EvalResult& r, const EvalOptions& o) {
  nlohmann::json j = nlohmann::json::parse(MetricsToJson(r.all));
  j["method"] = "nofusion";
  j["split"] = sim::SplitName(o.split);
  j["frames"] = r.frames;
  j["weights"] = o.weights;
  j["seen_20"] = {{"ap50", 100 * r.seen_20.ap50.ap}, {"ap70", 100 * r.seen_20.ap70.ap}};
  j["ms_per_frame"] = {{"voxelize", r.ms_voxelize}, {"backbone", r.ms_backbone}, {"head", r.ms_head}, {"decode", r.ms_decode},
                       {"threads", o.threads}};
  if (o.codec != "none")
    j["codec"] = {{"name", o.codec}, {"weights", o.codec == "learned" ? o.codec_weights : ""}, {"bytes_per_message", r.bytes_per_message},
                  {"ms_encode", r.ms_codec_encode}, {"ms_decode", r.ms_codec_decode}};
  return j.dump(1);
}

}  // namespace v2v::perception
