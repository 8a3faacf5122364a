// SenderPlausibility: per-sender consistency of what frames claim, beyond format validation
// (defence in depth: a sender with valid credentials can still send nonsense). A frame is
//   non_monotonic      if it has a higher sequence number than the sender's last accepted
//                      frame but a sweep start that is not later (time must move with seq);
//   off_period         if the fleet's sweep period is known and the sweep start did not move
//                      on by a whole number of periods (± a tenth of one), at least as many
//                      as the seq did: a sender numbers its sweeps, so n seqs take n periods
//                      or more (more where its sensor skipped sweeps);
//   implausible_motion if the sender's position moved faster than max_speed_mps (+ slack for
//                      pose noise) since its last accepted frame.
// Lower sequence numbers are the fusion window's business (out of order), not judged here.
// Only accepted frames update the state (the node Accept()s a frame that passed every check),
// so a forged or rate-limited frame cannot move the reference.
// Header-only: a few comparisons on the per-sweep path.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>

#include "runtime/messages.h"

namespace v2v::runtime {

enum class Plausibility : uint8_t { kOk = 0, kNonMonotonic, kImplausibleMotion, kOffPeriod };

class SenderPlausibility {
 public:
  // period_ns 0: sweep starts are not checked against a period.
  explicit SenderPlausibility(double max_speed_mps = 70.0, double slack_m = 5.0, int64_t period_ns = 0)
      : max_speed_(max_speed_mps), slack_(slack_m), period_ns_(period_ns) {}

  // Judges a frame's header against the sender's reference.
  Plausibility Judge(const FrameHeader& h) const {
    auto it = last_.find(h.sender_id);
    if (it != last_.end() && h.seq > it->second.seq) {
      const Last& l = it->second;
      if (h.sweep_start_ns <= l.sweep_start_ns) return Plausibility::kNonMonotonic;
      if (period_ns_ > 0) {
        const int64_t d = h.sweep_start_ns - l.sweep_start_ns;
        const int64_t periods = (d + period_ns_ / 2) / period_ns_;
        const int64_t off = d - periods * period_ns_;
        if (std::abs(off) > period_ns_ / 10 || static_cast<uint64_t>(periods) < h.seq - l.seq) return Plausibility::kOffPeriod;
      }
      const double dt = static_cast<double>(h.sweep_start_ns - l.sweep_start_ns) * 1e-9;
      if (std::hypot(h.pose.x - l.x, h.pose.y - l.y) > max_speed_ * dt + slack_) return Plausibility::kImplausibleMotion;
    }
    return Plausibility::kOk;
  }
  // The frame was accepted (by every check, not only this one): a newer one becomes the reference.
  void Accept(const FrameHeader& h) {
    auto it = last_.find(h.sender_id);
    if (it == last_.end() || h.seq > it->second.seq) last_[h.sender_id] = {h.seq, h.sweep_start_ns, h.pose.x, h.pose.y};
  }
  // Judge, and on kOk Accept.
  Plausibility Check(const FrameHeader& h) {
    const Plausibility p = Judge(h);
    if (p == Plausibility::kOk) Accept(h);
    return p;
  }

 private:
  struct Last {
    uint64_t seq = 0;
    int64_t sweep_start_ns = 0;
    double x = 0, y = 0;
  };
  double max_speed_, slack_;
  int64_t period_ns_;
  std::map<uint32_t, Last> last_;
};

}  // namespace v2v::runtime
