#include "perception/paired_bootstrap.h"

#include <algorithm>
#include <array>
#include <iterator>
#include <map>
#include <numeric>

#include "core/stats.h"

namespace v2v::perception {
namespace {

// One method's detections of all frames in global score order, matched once.
struct Ranked {
  std::vector<size_t> frame;      // frame of each detection
  std::vector<bool> tp50, tp70;   // true positive at IoU 0.5 / 0.7
  std::vector<double> l2_3s;      // forecast error at 3 s of a true positive at 0.5
  std::vector<int> gt_per_frame;
};

Ranked Rank(const std::vector<EvalFrame>& frames) {
  struct Entry {
    size_t frame;
    double score;
    bool tp50, tp70;
    double l2;
  };
  std::vector<Entry> e;
  Ranked r;
  for (size_t f = 0; f < frames.size(); ++f) {
    const EvalFrame& fr = frames[f];
    r.gt_per_frame.push_back(static_cast<int>(fr.ground_truth.size()));
    const std::vector<int> m50 = MatchInFrame(fr, 0.5), m70 = MatchInFrame(fr, 0.7);
    for (size_t d = 0; d < fr.detections.size(); ++d) {
      const double l2 = m50[d] >= 0 ? WaypointError(fr.detections[d].forecast,
                                                    fr.ground_truth[static_cast<size_t>(m50[d])].forecast, 5)
                                    : 0.0;
      e.push_back({f, fr.detections[d].score, m50[d] >= 0, m70[d] >= 0, l2});
    }
  }
  // As metrics.cc's global order: stable on ties, frame-major.
  std::stable_sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) { return a.score > b.score; });
  for (const Entry& x : e) {
    r.frame.push_back(x.frame);
    r.tp50.push_back(x.tp50);
    r.tp70.push_back(x.tp70);
    r.l2_3s.push_back(x.l2);
  }
  return r;
}

// ap50, ap70, l2_3s of the resample that holds frame f count[f] times.
std::array<double, 3> Score(const Ranked& r, const std::vector<int>& count) {
  int n_gt = 0;
  for (size_t f = 0; f < count.size(); ++f) n_gt += count[f] * r.gt_per_frame[f];
  std::vector<bool> tp50, tp70;
  std::vector<double> l2;
  tp50.reserve(r.frame.size());
  tp70.reserve(r.frame.size());
  l2.reserve(r.frame.size());
  for (size_t i = 0; i < r.frame.size(); ++i)
    for (int k = 0; k < count[r.frame[i]]; ++k) {
      tp50.push_back(r.tp50[i]);
      tp70.push_back(r.tp70[i]);
      l2.push_back(r.l2_3s[i]);
    }
  const size_t op = OperatingPoint(tp50, n_gt, 0.9);
  double sum = 0;
  int tps = 0;
  for (size_t i = 0; i < op; ++i)
    if (tp50[i]) sum += l2[i], ++tps;
  return {100 * ApFromRanked(tp50, n_gt), 100 * ApFromRanked(tp70, n_gt), tps > 0 ? sum / tps : 0.0};
}

// splitmix64: a fixed, portable stream (std:: distributions differ between libraries).
uint64_t Next(uint64_t& s) {
  uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

StatusOr<std::vector<PairedDifference>> PairedBootstrap(
    const std::vector<std::pair<std::string, const std::vector<EvalFrame>*>>& methods,
    const std::vector<std::pair<std::string, std::string>>& pairs, const BootstrapOptions& o) {
  if (o.resamples < 1) return InvalidArgumentError("bootstrap: resamples must be >= 1");
  if (methods.empty()) return std::vector<PairedDifference>{};
  const std::vector<EvalFrame>& first = *methods.front().second;
  std::map<std::string, size_t> index;
  for (size_t m = 0; m < methods.size(); ++m) {
    const std::vector<EvalFrame>& fr = *methods[m].second;
    if (fr.size() != first.size()) return InvalidArgumentError("bootstrap: " + methods[m].first + " has another frame count");
    for (size_t f = 0; f < fr.size(); ++f)
      if (fr[f].id != first[f].id) return InvalidArgumentError("bootstrap: " + methods[m].first + " frame " + fr[f].id + " is not " + first[f].id);
    index[methods[m].first] = m;
  }
  for (const auto& [a, b] : pairs)
    if (!index.count(a) || !index.count(b)) return InvalidArgumentError("bootstrap: unknown method in pair " + a + " / " + b);

  std::vector<Ranked> ranked;
  for (const auto& m : methods) ranked.push_back(Rank(*m.second));
  const size_t n = first.size();
  const std::vector<int> all(n, 1);
  std::vector<std::array<double, 3>> observed;
  for (const Ranked& r : ranked) observed.push_back(Score(r, all));
  // resampled[m][k]: method m's metrics on resample k.
  std::vector<std::vector<std::array<double, 3>>> resampled(methods.size());
  uint64_t state = o.seed;
  std::vector<int> count(n);
  for (int k = 0; k < o.resamples; ++k) {
    std::fill(count.begin(), count.end(), 0);
    for (size_t i = 0; i < n; ++i) ++count[static_cast<size_t>((Next(state) >> 11) * 0x1.0p-53 * static_cast<double>(n))];
    for (size_t m = 0; m < methods.size(); ++m) resampled[m].push_back(Score(ranked[m], count));
  }
  std::vector<PairedDifference> out;
  for (const auto& [a, b] : pairs)
    for (size_t q = 0; q < std::size(kPairedMetrics); ++q) {
      const size_t ia = index[a], ib = index[b];
      std::vector<double> d;
      for (int k = 0; k < o.resamples; ++k) d.push_back(resampled[ia][static_cast<size_t>(k)][q] - resampled[ib][static_cast<size_t>(k)][q]);
      PairedDifference p{a, b, kPairedMetrics[q], observed[ia][q] - observed[ib][q],
                         std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size()), Quantile(d, 0.025),
                         Quantile(d, 0.975)};
      out.push_back(p);
    }
  return out;
}

}  // namespace v2v::perception
