#include "aggregation/output_fusion.h"

#include <algorithm>
#include <cmath>

#include "perception/own_footprint.h"
#include "perception/targets.h"

namespace v2v::aggregation {

using perception::ScoredDetection;

ScoredDetection TransformDetection(const ScoredDetection& d, const Se2& T) {
  ScoredDetection o = d;
  o.box.center = T * d.box.center;
  o.box.heading = WrapAngle(d.box.heading + T.heading());
  for (size_t w = 0; w < o.forecast.waypoints.size(); ++w) o.forecast.waypoints[w] = T * d.forecast.waypoints[w];
  return o;
}

ScoredDetection AdvanceAlongForecast(const ScoredDetection& d, double dt_s) {
  if (!(dt_s > 0)) return d;
  // Polyline of the centre at t = 0, 0.5, ..., 3 s.
  std::vector<Eigen::Vector2d> p{d.box.center};
  for (const auto& w : d.forecast.waypoints) p.push_back(w);
  auto at = [&](double t) {
    const double u = t / kWaypointStepSeconds;
    int i = std::min(static_cast<int>(std::floor(u)), static_cast<int>(p.size()) - 2);
    i = std::max(i, 0);
    return Eigen::Vector2d(p[static_cast<size_t>(i)] + (u - i) * (p[static_cast<size_t>(i) + 1] - p[static_cast<size_t>(i)]));
  };
  ScoredDetection o = d;
  o.box.center = at(dt_s);
  for (int w = 0; w < kNumWaypoints; ++w) o.forecast.waypoints[static_cast<size_t>(w)] = at(dt_s + (w + 1) * kWaypointStepSeconds);
  const Eigen::Vector2d step = o.forecast.waypoints[0] - o.box.center;
  if (step.norm() > 0.5) {  // moving (> 1 m/s): face the direction of travel
    const double travel = std::atan2(step.y(), step.x());
    // Box heading is ambiguous by pi for the metric; keep the representation nearest the old one.
    const double diff = WrapAngle(travel - d.box.heading);
    o.box.heading = std::abs(diff) <= M_PI / 2 ? travel : WrapAngle(travel + M_PI);
  }
  return o;
}

std::vector<ScoredDetection> OutputMessage(std::vector<ScoredDetection> d, double min_score) {
  d.erase(std::remove_if(d.begin(), d.end(), [&](const ScoredDetection& x) { return !(x.score >= min_score); }), d.end());
  return d;
}

std::vector<ScoredDetection> FuseOutputs(const std::vector<ScoredDetection>& own, const std::vector<SenderDetections>& senders,
                                         const OutputFusionOptions& o, int* skipped) {
  std::vector<ScoredDetection> all = o.own_footprint ? perception::DropOnOwnFootprint(own, *o.own_footprint) : own;
  for (const SenderDetections& s : senders) {
    if (!std::isfinite(s.T_k_i.x()) || !std::isfinite(s.T_k_i.y()) || !std::isfinite(s.T_k_i.heading()) ||
        !std::isfinite(s.dt_s) || s.dt_s < 0 || s.dt_s > 0.5) {
      if (skipped) ++*skipped;
      continue;
    }
    for (const ScoredDetection& d : s.detections) {
      if (!d.box.center.allFinite() || !std::isfinite(d.score)) continue;
      ScoredDetection t = AdvanceAlongForecast(TransformDetection(d, s.T_k_i), s.dt_s);
      if (std::abs(t.box.center.x()) > o.x_half || std::abs(t.box.center.y()) > o.y_half) continue;
      if (o.own_footprint && perception::OnOwnFootprint(*o.own_footprint, t.box)) continue;
      all.push_back(t);
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const ScoredDetection& a, const ScoredDetection& b) { return a.score > b.score; });
  std::vector<ScoredDetection> kept;
  for (const ScoredDetection& d : all)
    if (!perception::SuppressedBy(kept, d, o.nms_iou)) kept.push_back(d);
  return kept;
}

}  // namespace v2v::aggregation
