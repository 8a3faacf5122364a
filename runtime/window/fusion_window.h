// FusionWindow: what a receiver fuses for one of its sweeps.
//
// Frames arrive (after the link model) with their sender, sequence number, sender sweep
// start and modelled arrival time. For the receiver's sweep starting at t, Collect(t)
// returns the latest frame per sender whose sweep start lies in [t - max_age, t + window]
// and that arrived by the deadline t + window, with its time delay dt = t - sender start
// (DESIGN.md's definition). Frames are counted and dropped when they repeat a (sender, seq)
// (duplicate), are older than the newest seen from that sender (out of order), or are
// older than max_age at insertion (stale); a frame that misses a sweep's deadline is
// counted late once and stays for the next sweep while it is young enough.
//
// T is the payload (a FeatureFrame, LidarFrame, ...): the window never looks inside it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

namespace v2v::runtime {

struct WindowOptions {
  int64_t window_ns = 100'000'000;   // deadline = receiver sweep start + window
  int64_t max_age_ns = 200'000'000;  // oldest sender sweep start fused, relative to t
};

enum class WindowVerdict : uint8_t { kAccepted = 0, kDuplicate = 1, kOutOfOrder = 2, kStale = 3 };

struct WindowCounters {
  uint64_t accepted = 0, duplicate = 0, out_of_order = 0, stale = 0, late = 0, replaced = 0;
};

template <typename T>
struct WindowEntry {
  uint32_t sender = 0;
  uint64_t seq = 0;
  int64_t sweep_start_ns = 0;
  int64_t arrival_ns = 0;
  int64_t delta_t_ns = 0;  // filled by Collect
  T payload;
};

template <typename T>
class FusionWindow {
 public:
  explicit FusionWindow(const WindowOptions& o = WindowOptions()) : o_(o) {}

  // `now_sweep_ns` is the receiver's current sweep start (for the stale test).
  WindowVerdict Insert(WindowEntry<T> e, int64_t now_sweep_ns) {
    Sender& s = senders_[e.sender];
    if (s.seen && e.seq == s.newest_seq) return Count(WindowVerdict::kDuplicate);
    if (s.seen && e.seq < s.newest_seq) return Count(WindowVerdict::kOutOfOrder);
    if (e.sweep_start_ns < now_sweep_ns - o_.max_age_ns) return Count(WindowVerdict::kStale);
    if (s.has_frame) ++counters_.replaced;  // a newer frame supersedes one never fused
    s.seen = true;
    s.newest_seq = e.seq;
    s.has_frame = true;
    s.late_counted = false;
    s.frame = std::move(e);
    return Count(WindowVerdict::kAccepted);
  }

  // The set to fuse for the receiver sweep starting at t (deadline t + window), sorted by
  // sender. Returned frames are consumed.
  std::vector<WindowEntry<T>> Collect(int64_t t_ns) {
    std::vector<WindowEntry<T>> out;
    const int64_t deadline = t_ns + o_.window_ns;
    for (auto& [id, s] : senders_) {
      if (!s.has_frame) continue;
      WindowEntry<T>& f = s.frame;
      if (f.sweep_start_ns < t_ns - o_.max_age_ns) {  // aged out without being fused
        s.has_frame = false;
        ++counters_.stale;
        continue;
      }
      if (f.sweep_start_ns > deadline) continue;  // belongs to a later sweep
      if (f.arrival_ns > deadline) {
        if (!s.late_counted) ++counters_.late, s.late_counted = true;
        continue;
      }
      f.delta_t_ns = t_ns - f.sweep_start_ns;
      out.push_back(std::move(f));
      s.has_frame = false;
    }
    return out;
  }

  const WindowCounters& counters() const { return counters_; }
  const WindowOptions& options() const { return o_; }

 private:
  struct Sender {
    bool seen = false;
    uint64_t newest_seq = 0;
    bool has_frame = false;
    bool late_counted = false;
    WindowEntry<T> frame;
  };
  WindowVerdict Count(WindowVerdict v) {
    switch (v) {
      case WindowVerdict::kAccepted: ++counters_.accepted; break;
      case WindowVerdict::kDuplicate: ++counters_.duplicate; break;
      case WindowVerdict::kOutOfOrder: ++counters_.out_of_order; break;
      case WindowVerdict::kStale: ++counters_.stale; break;
    }
    return v;
  }

  WindowOptions o_;
  std::map<uint32_t, Sender> senders_;
  WindowCounters counters_;
};

}  // namespace v2v::runtime
