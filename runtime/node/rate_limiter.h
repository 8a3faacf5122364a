// SenderRateLimiter: a token bucket per source, in sim time. A vehicle sends one frame per
// sweep (10 Hz); a publisher that floods (a bug, or an attack) would otherwise take the
// receiver's CPU and the link model's airtime from everyone else. Frames beyond `rate_hz`
// with a burst of `burst` are dropped before the link model and counted (kRateLimited).
// The node keys the buckets by the DDS writer a sample came from, not by the sender id it
// claims, so that a flood spoofing a vehicle's id spends the spoofer's budget, not the
// victim's.
// Header-only: a few lines of arithmetic on the per-sweep path.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>

namespace v2v::runtime {

class SenderRateLimiter {
 public:
  SenderRateLimiter(double rate_hz = 20.0, double burst = 5.0) : rate_hz_(rate_hz), burst_(burst) {}

  // True if `source` may send one more frame at sim time now_ns (and takes its token).
  bool Allow(uint64_t source, int64_t now_ns) {
    Bucket& b = buckets_[source];
    if (!b.seen) b = {burst_, now_ns, true};
    b.tokens = std::min(burst_, b.tokens + static_cast<double>(std::max<int64_t>(0, now_ns - b.last_ns)) * 1e-9 * rate_hz_);
    b.last_ns = std::max(b.last_ns, now_ns);
    if (b.tokens < 1.0) return false;
    b.tokens -= 1.0;
    return true;
  }

 private:
  struct Bucket {
    double tokens = 0;
    int64_t last_ns = 0;
    bool seen = false;
  };
  double rate_hz_, burst_;
  std::map<uint64_t, Bucket> buckets_;
};

}  // namespace v2v::runtime
