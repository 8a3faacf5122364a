// Paired bootstrap over frames (shared/DESIGN.md, "Fair comparison"): how far apart two
// methods scored on the same frames really are. Frames are drawn with replacement — the
// same draw for both methods, so how hard a frame is cancels out — each resample is scored
// exactly as metrics.h defines (global score order, all-point AP, operating point at recall
// 0.9 for l2), and the 2.5 / 97.5 % quantiles of the resampled differences bound the 95 %
// interval. Deterministic for a given seed. Torch-free.
//
// A resample repeats a drawn frame's detections in place; detections of different frames
// with exactly equal scores keep the original frames' order (not the draw's), which only
// matters for exact ties.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"
#include "perception/metrics.h"

namespace v2v::perception {

struct PairedDifference {
  std::string method, baseline;
  std::string metric;         // "ap50", "ap70" (percentage points) or "l2_3s" (metres)
  double observed = 0;        // method - baseline on all frames (what Evaluate gives)
  double mean = 0;            // mean over the resamples
  double ci95_lo = 0, ci95_hi = 0;
};

struct BootstrapOptions {
  int resamples = 1000;
  uint64_t seed = 2026;
};

inline constexpr const char* kPairedMetrics[] = {"ap50", "ap70", "l2_3s"};

// Every (method, baseline) pair of `pairs` (names from `methods`) on every metric of
// kPairedMetrics. All frame lists must hold the same frames (ids) in the same order:
// kInvalidArgument otherwise, or for an unknown name or resamples < 1.
StatusOr<std::vector<PairedDifference>> PairedBootstrap(
    const std::vector<std::pair<std::string, const std::vector<EvalFrame>*>>& methods,
    const std::vector<std::pair<std::string, std::string>>& pairs, const BootstrapOptions& options = BootstrapOptions());

// Whether the interval excludes 0 (the difference is not a tie at 95 %).
inline bool Separated(const PairedDifference& d) { return d.ci95_lo > 0 || d.ci95_hi < 0; }

}  // namespace v2v::perception
