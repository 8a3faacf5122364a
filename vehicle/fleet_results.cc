#include "vehicle/fleet_results.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "sim/bev_render.h"
#include "sim/lidar.h"
#include "vehicle/offline_reference.h"

namespace v2v::vehicle {
namespace {

// The metrics schema of every report (perception::MetricsToJson), without the PR curves.
nlohmann::json MetricsJson(const perception::Metrics& m) { return nlohmann::json::parse(perception::MetricsToJson(m, false)); }

// (vehicle, frame) -> (CRC-32C, bytes) of what the node sent, from its metrics lines.
std::map<vehicle::FrameKey, std::pair<uint32_t, size_t>> SentFrames(const std::string& dir, const std::vector<uint32_t>& sdvs) {
  std::map<vehicle::FrameKey, std::pair<uint32_t, size_t>> sent;
  for (uint32_t v : sdvs) {
    std::ifstream in(std::filesystem::path(dir) / ("node_" + std::to_string(v) + ".jsonl"));
    std::string line;
    while (std::getline(in, line)) {
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object() || j.value("type", "") != "sweep") continue;
      sent[{v, j.value("frame", uint64_t{0})}] = {j.value("crc32c", uint32_t{0}), j.value("sent_bytes", size_t{0})};
    }
  }
  return sent;
}

}  // namespace

std::string FleetAccuracyJson(const vehicle::FleetScore& score) {
  nlohmann::json acc = MetricsJson(score.all);
  acc["frames_scored"] = score.frames_scored;
  acc["frames_missing"] = score.frames_missing;
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [v, m] : score.per_vehicle) per[std::to_string(v)] = MetricsJson(m);
  acc["per_vehicle"] = per;
  return acc.dump();
}

std::string FleetScoreLine(const std::string& what, const vehicle::FleetScore& score) {
  char line[512];
  std::snprintf(line, sizeof(line),
                "%s, %d vehicle-frames, %d missing): AP@0.5 %.1f  AP@0.7 %.1f  l2 1/2/3 s %.2f/%.2f/%.2f m  TCR %.2f %%\n", what.c_str(),
                score.frames_scored, score.frames_missing, score.all.ap50.ap * 100, score.all.ap70.ap * 100,
                score.all.forecast.l2_1s, score.all.forecast.l2_2s, score.all.forecast.l2_3s, score.all.forecast.tcr_percent);
  return line;
}

StatusOr<FleetResults> AddFleetResults(const FleetResultsOptions& o, const sim::Scene& scene, const std::vector<uint32_t>& sdvs,
                                       int first_frame, int num_frames, const vehicle::FleetScorer& scorer,
                                       std::string* report_json) {
  nlohmann::json report = nlohmann::json::parse(*report_json, nullptr, false);
  if (report.is_discarded()) return InternalError("fleet: the launcher's report is not JSON");
  const auto frames = scorer.Frames();
  const vehicle::FleetScore score = vehicle::ScoreFleet(scene, sdvs, first_frame, num_frames, frames);
  FleetResults r;
  std::ostringstream t;
  nlohmann::json acc = nlohmann::json::parse(FleetAccuracyJson(score));
  acc["method"] = aggregation::MethodName(o.pipeline.method);
  acc["scorer_rejected"] = scorer.Rejected().Rejected();
  report["accuracy"] = acc;
  char line[512];
  t << "\n" << FleetScoreLine(std::string("online score (") + aggregation::MethodName(o.pipeline.method), score);
  // The picture: the first vehicle's last frame, every SDV's sweep, its fused detections.
  if (!sdvs.empty()) {
    const int last = first_frame + num_frames - 1;
    auto it = frames.find({sdvs[0], static_cast<uint64_t>(last)});
    if (it != frames.end()) {
      const sim::RayCaster caster(scene);
      std::vector<sim::LidarSweep> sweeps;
      for (uint32_t v : sdvs) sweeps.push_back(caster.CastFrame(static_cast<int>(v), last, 2));
      sim::BevRenderOptions bo;
      bo.both_panels = false;
      for (const runtime::Detection& d : it->second.detections)
        if (d.score >= 0.5) bo.detections.push_back(RotatedBox{Eigen::Vector2d(d.x, d.y), d.length, d.width, d.heading});
      bo.detections_label = std::string("vehicle ") + std::to_string(sdvs[0]) + "'s " +
                            aggregation::MethodName(o.pipeline.method) + " detections (score >= 0.5), as published";
      const std::string png = (std::filesystem::path(o.out_dir) / "bev.png").string();
      V2V_RETURN_IF_ERROR(sim::RenderBevPng(scene, last, sweeps, png, bo));
      t << "picture: " << png << "\n";
    }
  }
  if (o.verify) {
    V2V_ASSIGN_OR_RETURN(const auto reference,
                         vehicle::OfflineReference(o.pipeline, scene, o.grid, sdvs, first_frame, num_frames));
    const vehicle::ConsistencyReport c = vehicle::CompareWithReference(reference, frames, SentFrames(o.out_dir, sdvs));
    report["consistency"] = {{"ok", c.ok()}, {"frames_compared", c.frames_compared}, {"frames_missing", c.frames_missing},
                             {"bitstream_mismatches", c.bitstream_mismatches}, {"count_mismatches", c.count_mismatches},
                             {"max_position_error_m", c.max_position_error_m}, {"max_score_error", c.max_score_error}};
    std::snprintf(line, sizeof(line),
                  "consistency with the offline path: %s — %d frames compared, %d missing, %d bitstream and %d detection-count "
                  "mismatches, max position error %.2g m, max score error %.2g\n",
                  c.ok() ? "IDENTICAL" : "DIFFERENT", c.frames_compared, c.frames_missing, c.bitstream_mismatches,
                  c.count_mismatches, c.max_position_error_m, c.max_score_error);
    t << line;
    r.verified = c.ok();
  }
  *report_json = report.dump(2);
  V2V_RETURN_IF_ERROR(WriteFileAtomically((std::filesystem::path(o.out_dir) / "report.json").string(), *report_json + "\n"));
  r.table = t.str();
  return r;
}

}  // namespace v2v::vehicle
