#include "perception/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "core/atomic_file.h"

namespace v2v::perception {
namespace {

struct Ranked {
  size_t frame, det;
  double score;
};

std::vector<Ranked> GlobalOrder(const std::vector<EvalFrame>& frames) {
  std::vector<Ranked> r;
  for (size_t f = 0; f < frames.size(); ++f)
    for (size_t d = 0; d < frames[f].detections.size(); ++d) r.push_back({f, d, frames[f].detections[d].score});
  // Stable on ties so results do not depend on the sort implementation.
  std::stable_sort(r.begin(), r.end(), [](const Ranked& a, const Ranked& b) { return a.score > b.score; });
  return r;
}

// Greedy matching in global score order; match[i] = ground-truth index or -1. A frame's
// matches depend only on its own detections' order, so this is MatchInFrame per frame.
std::vector<int> Match(const std::vector<EvalFrame>& frames, const std::vector<Ranked>& order, double thr) {
  std::vector<std::vector<int>> per_frame(frames.size());
  for (size_t f = 0; f < frames.size(); ++f) per_frame[f] = MatchInFrame(frames[f], thr);
  std::vector<int> match(order.size(), -1);
  for (size_t i = 0; i < order.size(); ++i) match[i] = per_frame[order[i].frame][order[i].det];
  return match;
}

int CountGroundTruth(const std::vector<EvalFrame>& frames) {
  int n = 0;
  for (const EvalFrame& f : frames) n += static_cast<int>(f.ground_truth.size());
  return n;
}

}  // namespace

std::vector<int> MatchInFrame(const EvalFrame& fr, double thr) {
  std::vector<size_t> order(fr.detections.size());
  std::iota(order.begin(), order.end(), size_t{0});
  // Stable on ties, as the global order (GlobalOrder) within one frame.
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return fr.detections[a].score > fr.detections[b].score; });
  std::vector<bool> used(fr.ground_truth.size(), false);
  std::vector<int> match(fr.detections.size(), -1);
  for (size_t d : order) {
    const RotatedBox& b = fr.detections[d].box;
    double best = -1.0;
    int best_j = -1;
    for (size_t j = 0; j < fr.ground_truth.size(); ++j) {
      if (used[j]) continue;
      const double iou = IoU(b, fr.ground_truth[j].box);
      if (iou > best) best = iou, best_j = static_cast<int>(j);
    }
    if (best_j >= 0 && best >= thr) {
      used[static_cast<size_t>(best_j)] = true;
      match[d] = best_j;
    }
  }
  return match;
}

double ApFromRanked(const std::vector<bool>& true_positive, int num_ground_truth, PrCurve* curve) {
  if (num_ground_truth <= 0) return 0.0;
  std::vector<double> recall, precision;
  recall.reserve(true_positive.size());
  precision.reserve(true_positive.size());
  int tp = 0;
  for (size_t i = 0; i < true_positive.size(); ++i) {
    tp += true_positive[i];
    recall.push_back(static_cast<double>(tp) / num_ground_truth);
    precision.push_back(static_cast<double>(tp) / static_cast<double>(i + 1));
  }
  // All-point interpolation over the precision envelope.
  std::vector<double> env = precision;
  for (size_t i = env.size(); i-- > 1;) env[i - 1] = std::max(env[i - 1], env[i]);
  double ap = 0.0, prev_recall = 0.0;
  for (size_t i = 0; i < env.size(); ++i) {
    ap += (recall[i] - prev_recall) * env[i];
    prev_recall = recall[i];
  }
  if (curve) {
    curve->recall = std::move(recall);
    curve->precision = std::move(precision);
  }
  return ap;
}

size_t OperatingPoint(const std::vector<bool>& true_positive, int num_ground_truth, double recall_target) {
  const size_t n = true_positive.size();
  int tp = 0, best_tp = 0;
  size_t best_k = n;
  for (size_t i = 0; i < n; ++i) {
    tp += true_positive[i];
    if (tp > best_tp) best_tp = tp, best_k = i + 1;
    if (num_ground_truth > 0 && static_cast<double>(tp) / num_ground_truth >= recall_target) return i + 1;
  }
  return best_k;
}

ApResult AveragePrecision(const std::vector<EvalFrame>& frames, double thr) {
  ApResult r;
  r.num_ground_truth = CountGroundTruth(frames);
  const std::vector<Ranked> order = GlobalOrder(frames);
  r.num_detections = static_cast<int>(order.size());
  if (r.num_ground_truth == 0) return r;
  const std::vector<int> match = Match(frames, order, thr);
  std::vector<bool> tp(order.size());
  for (size_t i = 0; i < order.size(); ++i) tp[i] = match[i] >= 0;
  r.ap = ApFromRanked(tp, r.num_ground_truth, &r.curve);
  for (const Ranked& o : order) r.curve.score.push_back(o.score);
  return r;
}

RotatedBox ForecastBox(const RotatedBox& box, const Trajectory& f, int i) {
  RotatedBox b = box;
  const Eigen::Vector2d prev = i == 0 ? box.center : f.waypoints[static_cast<size_t>(i - 1)];
  const Eigen::Vector2d cur = f.waypoints[static_cast<size_t>(i)];
  b.center = cur;
  const Eigen::Vector2d step = cur - prev;
  if (step.norm() > 0.2) {  // moving: point along the motion; keep the original sense
    const double h = std::atan2(step.y(), step.x());
    const double d = WrapAngle(h - box.heading);
    b.heading = std::abs(d) > kPi / 2 ? WrapAngle(h + kPi) : h;
  }
  return b;
}

ForecastResult EvaluateForecast(const std::vector<EvalFrame>& frames, double recall_target, double tau) {
  ForecastResult r;
  const int n_gt = CountGroundTruth(frames);
  const std::vector<Ranked> order = GlobalOrder(frames);
  if (order.empty()) return r;
  const std::vector<int> match = Match(frames, order, 0.5);
  std::vector<bool> tp(order.size());
  for (size_t i = 0; i < order.size(); ++i) tp[i] = match[i] >= 0;
  const size_t k = OperatingPoint(tp, n_gt, recall_target);
  r.score_threshold = order[k - 1].score;
  r.detections_at_operating_point = static_cast<int>(k);
  double l2[3] = {0, 0, 0};
  for (size_t i = 0; i < k; ++i) {
    if (match[i] < 0) continue;
    ++r.true_positives;
    const Trajectory& det = frames[order[i].frame].detections[order[i].det].forecast;
    const Trajectory& gt = frames[order[i].frame].ground_truth[static_cast<size_t>(match[i])].forecast;
    for (int s = 0; s < 3; ++s) l2[s] += WaypointError(det, gt, 2 * s + 1);
  }
  r.recall = n_gt > 0 ? static_cast<double>(r.true_positives) / n_gt : 0.0;
  if (r.true_positives > 0) {
    r.l2_1s = l2[0] / r.true_positives;
    r.l2_2s = l2[1] / r.true_positives;
    r.l2_3s = l2[2] / r.true_positives;
  }
  // TCR among the operating point's detections, frame by frame.
  std::map<size_t, std::vector<size_t>> by_frame;
  for (size_t i = 0; i < k; ++i) by_frame[order[i].frame].push_back(order[i].det);
  int colliding = 0;
  for (const auto& [f, dets] : by_frame) {
    const EvalFrame& fr = frames[f];
    for (size_t a = 0; a < dets.size(); ++a) {
      bool hit = false;
      for (int w = 0; w < kNumWaypoints && !hit; ++w) {
        const ScoredDetection& da = fr.detections[dets[a]];
        const RotatedBox ba = ForecastBox(da.box, da.forecast, w);
        for (size_t b = 0; b < dets.size() && !hit; ++b) {
          if (a == b) continue;
          const ScoredDetection& db = fr.detections[dets[b]];
          hit = IoU(ba, ForecastBox(db.box, db.forecast, w)) > tau;
        }
      }
      colliding += hit;
    }
  }
  r.tcr_percent = 100.0 * colliding / static_cast<double>(k);
  return r;
}

Metrics Evaluate(const std::vector<EvalFrame>& frames) {
  return {AveragePrecision(frames, 0.5), AveragePrecision(frames, 0.7), EvaluateForecast(frames)};
}

namespace {

using nlohmann::json;

Status ParseBox(const json& j, const std::string& where, RotatedBox* b, Trajectory* f) {
  for (const char* k : {"x", "y", "length", "width", "heading"})
    if (!j.contains(k) || !j[k].is_number()) return InvalidArgumentError(where + ": missing number '" + k + "'");
  b->center = Eigen::Vector2d(j["x"].get<double>(), j["y"].get<double>());
  b->length = j["length"].get<double>();
  b->width = j["width"].get<double>();
  b->heading = j["heading"].get<double>();
  for (double v : {b->center.x(), b->center.y(), b->length, b->width, b->heading})
    if (!std::isfinite(v)) return InvalidArgumentError(where + ": non-finite box value");
  if (b->length <= 0 || b->width <= 0) return InvalidArgumentError(where + ": length and width must be > 0");
  const auto it = j.find("future");
  if (it == j.end()) {  // no forecast: stationary
    f->waypoints.fill(b->center);
    return Status::Ok();
  }
  if (!it->is_array() || it->size() != static_cast<size_t>(kNumWaypoints))
    return InvalidArgumentError(where + ": 'future' must hold 6 [x, y] waypoints");
  for (int i = 0; i < kNumWaypoints; ++i) {
    const json& w = (*it)[static_cast<size_t>(i)];
    if (!w.is_array() || w.size() != 2 || !w[0].is_number() || !w[1].is_number())
      return InvalidArgumentError(where + ": waypoint " + std::to_string(i) + " must be [x, y]");
    f->waypoints[static_cast<size_t>(i)] = Eigen::Vector2d(w[0].get<double>(), w[1].get<double>());
    if (!f->waypoints[static_cast<size_t>(i)].allFinite()) return InvalidArgumentError(where + ": non-finite waypoint");
  }
  return Status::Ok();
}

StatusOr<std::map<std::string, json>> ReadFrames(const std::string& path) {
  V2V_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  json root = json::parse(text, nullptr, false);
  if (root.is_discarded() || !root.is_object() || !root.contains("frames") || !root["frames"].is_array())
    return DataLossError(path + ": not a scoring file (expected {\"frames\": [...]})");
  std::map<std::string, json> out;
  for (const json& f : root["frames"]) {
    if (!f.is_object() || !f.contains("id") || !f["id"].is_string())
      return InvalidArgumentError(path + ": every frame needs a string 'id'");
    if (!out.emplace(f["id"].get<std::string>(), f).second)
      return InvalidArgumentError(path + ": duplicate frame id '" + f["id"].get<std::string>() + "'");
  }
  return out;
}

}  // namespace

StatusOr<std::vector<EvalFrame>> LoadScoringFiles(const std::string& gt_path, const std::string& det_path) {
  V2V_ASSIGN_OR_RETURN(auto gt, ReadFrames(gt_path));
  V2V_ASSIGN_OR_RETURN(auto det, ReadFrames(det_path));
  for (const auto& [id, f] : det)
    if (!gt.count(id)) return InvalidArgumentError(det_path + ": frame '" + id + "' is not in the ground truth");
  std::vector<EvalFrame> frames;
  for (const auto& [id, g] : gt) {
    EvalFrame ef;
    ef.id = id;
    const json objects = g.value("objects", json::array());
    if (!objects.is_array()) return InvalidArgumentError(gt_path + ": frame '" + id + "': 'objects' must be an array");
    for (size_t i = 0; i < objects.size(); ++i) {
      GroundTruthObject o;
      V2V_RETURN_IF_ERROR(ParseBox(objects[i], gt_path + ": frame '" + id + "' object " + std::to_string(i), &o.box, &o.forecast));
      ef.ground_truth.push_back(o);
    }
    auto it = det.find(id);
    if (it != det.end()) {
      const json dets = it->second.value("detections", json::array());
      if (!dets.is_array()) return InvalidArgumentError(det_path + ": frame '" + id + "': 'detections' must be an array");
      for (size_t i = 0; i < dets.size(); ++i) {
        ScoredDetection d;
        const std::string where = det_path + ": frame '" + id + "' detection " + std::to_string(i);
        V2V_RETURN_IF_ERROR(ParseBox(dets[i], where, &d.box, &d.forecast));
        if (!dets[i].contains("score") || !dets[i]["score"].is_number() || !std::isfinite(dets[i]["score"].get<double>()))
          return InvalidArgumentError(where + ": missing finite 'score'");
        d.score = dets[i]["score"].get<double>();
        ef.detections.push_back(d);
      }
    }
    frames.push_back(std::move(ef));
  }
  return frames;
}

Status WriteScoringFiles(const std::vector<EvalFrame>& frames, const std::string& gt_path, const std::string& det_path) {
  auto box = [](const RotatedBox& b, const Trajectory& f) {
    json j{{"x", b.center.x()}, {"y", b.center.y()}, {"length", b.length}, {"width", b.width}, {"heading", b.heading}};
    json fut = json::array();
    for (const Eigen::Vector2d& w : f.waypoints) fut.push_back({w.x(), w.y()});
    j["future"] = fut;
    return j;
  };
  json gt{{"frames", json::array()}}, det{{"frames", json::array()}};
  for (const EvalFrame& f : frames) {
    json objects = json::array(), dets = json::array();
    for (const GroundTruthObject& o : f.ground_truth) objects.push_back(box(o.box, o.forecast));
    for (const ScoredDetection& d : f.detections) {
      json j = box(d.box, d.forecast);
      j["score"] = d.score;
      dets.push_back(j);
    }
    gt["frames"].push_back({{"id", f.id}, {"objects", objects}});
    det["frames"].push_back({{"id", f.id}, {"detections", dets}});
  }
  if (!gt_path.empty()) V2V_RETURN_IF_ERROR(WriteFileAtomically(gt_path, gt.dump() + "\n"));
  return WriteFileAtomically(det_path, det.dump() + "\n");
}

Status WriteScoringDump(const std::string& dir, const std::vector<std::pair<std::string, const std::vector<EvalFrame>*>>& methods) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoError("cannot create " + dir + ": " + ec.message());
  for (size_t i = 0; i < methods.size(); ++i)
    V2V_RETURN_IF_ERROR(WriteScoringFiles(*methods[i].second, i == 0 ? (std::filesystem::path(dir) / "gt.json").string() : "",
                                          (std::filesystem::path(dir) / (methods[i].first + "_det.json")).string()));
  return Status::Ok();
}

std::vector<EvalFrame> DropBelowScore(std::vector<EvalFrame> frames, double min_score) {
  for (EvalFrame& f : frames)
    f.detections.erase(std::remove_if(f.detections.begin(), f.detections.end(),
                                      [&](const ScoredDetection& d) { return d.score < min_score; }),
                       f.detections.end());
  return frames;
}

namespace {

// A PR curve at plot resolution: one point per ranked detection is ~10^5 points (megabytes
// of JSON) for a test split; every k-th point and the last keep its shape within 1/kMax.
json ThinCurve(const PrCurve& c) {
  constexpr size_t kMax = 500;
  const size_t n = c.recall.size(), k = std::max<size_t>(1, (n + kMax - 1) / kMax);
  std::vector<double> r, p;
  for (size_t i = 0; i < n; i += k) r.push_back(c.recall[i]), p.push_back(c.precision[i]);
  if (n > 0 && (n - 1) % k != 0) r.push_back(c.recall[n - 1]), p.push_back(c.precision[n - 1]);
  return {{"recall", r}, {"precision", p}, {"points_of", n}};
}

}  // namespace

std::string MetricsToJson(const Metrics& m, bool pr_curves) {
  json j;
  j["ap50"] = m.ap50.ap * 100;
  j["ap70"] = m.ap70.ap * 100;
  j["num_ground_truth"] = m.ap50.num_ground_truth;
  j["num_detections"] = m.ap50.num_detections;
  j["l2_1s"] = m.forecast.l2_1s;
  j["l2_2s"] = m.forecast.l2_2s;
  j["l2_3s"] = m.forecast.l2_3s;
  j["tcr_percent"] = m.forecast.tcr_percent;
  j["operating_point"] = {{"score_threshold", m.forecast.score_threshold},
                          {"recall", m.forecast.recall},
                          {"detections", m.forecast.detections_at_operating_point},
                          {"true_positives", m.forecast.true_positives}};
  if (pr_curves) {
    j["pr_curve_iou50"] = ThinCurve(m.ap50.curve);
    j["pr_curve_iou70"] = ThinCurve(m.ap70.curve);
  }
  return j.dump(1);
}

std::string MetricsTable(const Metrics& m) {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "| AP@0.5 | AP@0.7 | l2 1 s | l2 2 s | l2 3 s | TCR | objects | detections |\n"
                "|---|---|---|---|---|---|---|---|\n"
                "| %.1f | %.1f | %.2f | %.2f | %.2f | %.2f | %d | %d |\n"
                "operating point: score >= %.3f, recall %.3f (%d true positives at IoU 0.5)\n",
                100 * m.ap50.ap, 100 * m.ap70.ap, m.forecast.l2_1s, m.forecast.l2_2s, m.forecast.l2_3s,
                m.forecast.tcr_percent, m.ap50.num_ground_truth, m.ap50.num_detections, m.forecast.score_threshold,
                m.forecast.recall, m.forecast.true_positives);
  return buf;
}

EvalFrame MakeEvalFrame(std::string id, std::vector<GroundTruthObject> scored, const std::vector<RotatedBox>& ignored,
                        const std::vector<ScoredDetection>& detections) {
  EvalFrame f{std::move(id), std::move(scored), {}};
  for (const ScoredDetection& d : detections) {
    double best_ignored = 0, best_gt = 0;
    for (const RotatedBox& b : ignored) best_ignored = std::max(best_ignored, IoU(d.box, b));
    for (const GroundTruthObject& o : f.ground_truth) best_gt = std::max(best_gt, IoU(d.box, o.box));
    if (!(best_ignored > 0.1 && best_ignored >= best_gt)) f.detections.push_back(d);
  }
  return f;
}

}  // namespace v2v::perception
