#include "perception/targets.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "perception/own_footprint.h"

namespace v2v::perception {

CellTargets MakeTargets(const BevGrid& g, const std::vector<GroundTruthObject>& objects) {
  const int rows = g.OutRows(), cols = g.OutCols();
  const size_t plane = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  CellTargets t;
  t.cls.assign(plane, 0.0f);
  t.box.assign(plane * kBoxValues, 0.0f);
  t.forecast.assign(plane * kForecastValues, 0.0f);
  const double cell = g.OutCell();
  auto set = [&](size_t idx, int r, int c, const GroundTruthObject& o) {
    if (t.cls[idx] == 0.0f) ++t.positives;
    t.cls[idx] = 1.0f;
    const double dx = (o.box.center.x() - g.OutCellX(r)) / cell, dy = (o.box.center.y() - g.OutCellY(c)) / cell;
    const float vals[kBoxValues] = {static_cast<float>(dx), static_cast<float>(dy),
                                    static_cast<float>(std::log(std::max(0.1, o.box.length))),
                                    static_cast<float>(std::log(std::max(0.1, o.box.width))),
                                    static_cast<float>(std::sin(o.box.heading)), static_cast<float>(std::cos(o.box.heading))};
    for (int k = 0; k < kBoxValues; ++k) t.box[plane * static_cast<size_t>(k) + idx] = vals[k];
    for (int w = 0; w < kNumWaypoints; ++w) {
      const Eigen::Vector2d d = (o.forecast.waypoints[static_cast<size_t>(w)] - o.box.center) / kWaypointScale;
      t.forecast[plane * static_cast<size_t>(2 * w) + idx] = static_cast<float>(d.x());
      t.forecast[plane * static_cast<size_t>(2 * w + 1) + idx] = static_cast<float>(d.y());
    }
  };
  for (const GroundTruthObject& o : objects) {
    const double reach = 0.5 * std::hypot(o.box.length, o.box.width);
    const int r0 = std::max(0, static_cast<int>(std::floor((o.box.center.x() - reach - g.x_min) / cell)));
    const int r1 = std::min(rows - 1, static_cast<int>(std::floor((o.box.center.x() + reach - g.x_min) / cell)));
    const int c0 = std::max(0, static_cast<int>(std::floor((o.box.center.y() - reach - g.y_min) / cell)));
    const int c1 = std::min(cols - 1, static_cast<int>(std::floor((o.box.center.y() + reach - g.y_min) / cell)));
    bool any = false;
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c)
        if (o.box.Contains(Eigen::Vector2d(g.OutCellX(r), g.OutCellY(c)))) {
          set(static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(c), r, c, o);
          any = true;
        }
    if (!any) {
      const int r = static_cast<int>(std::floor((o.box.center.x() - g.x_min) / cell));
      const int c = static_cast<int>(std::floor((o.box.center.y() - g.y_min) / cell));
      if (r >= 0 && r < rows && c >= 0 && c < cols) set(static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(c), r, c, o);
    }
  }
  return t;
}

bool SuppressedBy(const std::vector<ScoredDetection>& kept, const ScoredDetection& d, double iou) {
  for (const ScoredDetection& k : kept)
    if ((k.box.center - d.box.center).squaredNorm() < 400.0 && IoU(k.box, d.box) > iou) return true;
  return false;
}

namespace {

// k := the score-weighted mean of the candidates that overlap it (k itself is one of them).
// Sizes are averaged in log space as the head regresses them, headings as unit vectors,
// forecasts as offsets from each candidate's centre.
void VoteBox(const std::vector<ScoredDetection>& candidates, double iou, ScoredDetection& k) {
  const RotatedBox ref = k.box;
  double w = 0, log_l = 0, log_w = 0, sin_h = 0, cos_h = 0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector2d, kNumWaypoints> offsets;
  for (Eigen::Vector2d& v : offsets) v.setZero();
  for (const ScoredDetection& d : candidates) {
    if (!((d.box.center - ref.center).squaredNorm() <= 400.0 && std::cos(d.box.heading - ref.heading) > 0.0 &&
          IoU(d.box, ref) >= iou))
      continue;
    const double a = d.score;
    w += a;
    centre += a * d.box.center;
    log_l += a * std::log(d.box.length);
    log_w += a * std::log(d.box.width);
    sin_h += a * std::sin(d.box.heading);
    cos_h += a * std::cos(d.box.heading);
    for (size_t q = 0; q < offsets.size(); ++q) offsets[q] += a * (d.forecast.waypoints[q] - d.box.center);
  }
  if (!(w > 0)) return;
  k.box.center = centre / w;
  k.box.length = std::exp(log_l / w);
  k.box.width = std::exp(log_w / w);
  k.box.heading = std::atan2(sin_h, cos_h);
  for (size_t q = 0; q < offsets.size(); ++q) k.forecast.waypoints[q] = k.box.center + offsets[q] / w;
}

}  // namespace

std::vector<ScoredDetection> Decode(const BevGrid& g, const float* scores, const float* box, const float* forecast,
                                    const DecodeOptions& o) {
  const int rows = g.OutRows(), cols = g.OutCols();
  const size_t plane = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  std::vector<size_t> cand;
  for (size_t i = 0; i < plane; ++i)
    if (std::isfinite(scores[i]) && scores[i] >= o.score_threshold) cand.push_back(i);
  std::sort(cand.begin(), cand.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  std::vector<ScoredDetection> kept, candidates;
  const double cell = g.OutCell();
  for (size_t idx : cand) {
    if (static_cast<int>(kept.size()) >= o.max_detections) break;
    const int r = static_cast<int>(idx / static_cast<size_t>(cols)), c = static_cast<int>(idx % static_cast<size_t>(cols));
    auto v = [&](int k) { return static_cast<double>(box[plane * static_cast<size_t>(k) + idx]); };
    ScoredDetection d;
    d.score = scores[idx];
    d.box.center = Eigen::Vector2d(g.OutCellX(r) + v(0) * cell, g.OutCellY(c) + v(1) * cell);
    d.box.length = std::exp(std::clamp(v(2), -2.0, 3.5));
    d.box.width = std::exp(std::clamp(v(3), -2.0, 2.5));
    d.box.heading = std::atan2(v(4), v(5));
    if (!d.box.center.allFinite() || !std::isfinite(d.box.heading) || !std::isfinite(d.box.length) ||
        !std::isfinite(d.box.width))
      continue;
    bool finite = true;  // a broken head's NaN/inf cell is no detection, and never votes
    for (int w = 0; w < kNumWaypoints; ++w) {
      d.forecast.waypoints[static_cast<size_t>(w)] =
          d.box.center + kWaypointScale * Eigen::Vector2d(forecast[plane * static_cast<size_t>(2 * w) + idx],
                                                          forecast[plane * static_cast<size_t>(2 * w + 1) + idx]);
      finite = finite && d.forecast.waypoints[static_cast<size_t>(w)].allFinite();
    }
    if (!finite) continue;
    if (o.own_footprint && OnOwnFootprint(*o.own_footprint, d.box)) continue;
    candidates.push_back(d);
    if (!SuppressedBy(kept, d, o.nms_iou)) kept.push_back(d);
  }
  if (o.vote_iou > 0)
    for (ScoredDetection& k : kept) VoteBox(candidates, o.vote_iou, k);
  return kept;
}

}  // namespace v2v::perception
