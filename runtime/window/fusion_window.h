// FusionWindow: what a receiver fuses for one of its sweeps.
//
// Frames arrive (after the link model) with their sender, sequence number, sender sweep
// start and modelled arrival time. For the receiver's sweep starting at t, Collect(t)
// returns per sender the newest frame whose sweep start lies in [t - max_age, t] and that
// arrived by the deadline t + window, with its time delay dt = t - sender start >= 0
// (DESIGN.md's definition); frames that start after t wait for a later sweep. Frames are
// counted and dropped when they repeat a (sender, seq) (duplicate), are older than the
// newest seen from that sender (out of order), or are older than max_age at insertion or
// before being fused (stale); an eligible frame that misses a sweep's deadline is counted
// late once and stays for the next sweep while it is young enough; older frames passed
// over by a newer fused one are counted replaced.
//
// T is the payload (a FeatureFrame, LidarFrame, ...): the window never looks inside it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

namespace v2v::runtime {

// A vehicle node's deadline after its sweep start (NodeOptions, the node spec's
// link.window_ms): 1.5 sweep periods. A node computes on one thread and has two jobs per
// period, publishing at each sweep's end and fusing at each deadline; at 1.5 periods they
// fall due half a period apart, so neither starts behind the other. (At 2 periods both fell
// due at the same instant and every fusion started a publish late: 33 % of events more than
// 20 ms late at real time, 0 % at 1.5; docs/bench/vehicle.md.) A frame of a sender whose sweep
// started just before the receiver's has 50 ms of link latency left (p99 4 ms on the default
// radio link); a slower link wants a longer window.
inline constexpr int64_t kNodeDeadlineNs = 150'000'000;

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
    s.seen = true;
    s.newest_seq = e.seq;
    s.frames.push_back({std::move(e), false});
    if (s.frames.size() > kMaxPerSender) {
      s.frames.erase(s.frames.begin());
      ++counters_.replaced;
    }
    return Count(WindowVerdict::kAccepted);
  }

  // The set to fuse for the receiver sweep starting at t (deadline t + window), sorted by
  // sender. Returned frames, and older ones of the same sender, are consumed.
  std::vector<WindowEntry<T>> Collect(int64_t t_ns) {
    std::vector<WindowEntry<T>> out;
    const int64_t deadline = t_ns + o_.window_ns;
    for (auto& [id, s] : senders_) {
      auto& q = s.frames;
      while (!q.empty() && q.front().entry.sweep_start_ns < t_ns - o_.max_age_ns) {
        q.erase(q.begin());
        ++counters_.stale;
      }
      int pick = -1;
      for (int i = 0; i < static_cast<int>(q.size()); ++i) {
        Held& h = q[static_cast<size_t>(i)];
        if (h.entry.sweep_start_ns > t_ns) break;  // frames are in seq (= time) order
        if (h.entry.arrival_ns <= deadline) {
          pick = i;
        } else if (!h.late_counted) {
          h.late_counted = true;
          ++counters_.late;
        }
      }
      if (pick < 0) continue;
      counters_.replaced += static_cast<uint64_t>(pick);
      WindowEntry<T> e = std::move(q[static_cast<size_t>(pick)].entry);
      e.delta_t_ns = t_ns - e.sweep_start_ns;
      out.push_back(std::move(e));
      q.erase(q.begin(), q.begin() + pick + 1);
    }
    return out;
  }

  const WindowCounters& counters() const { return counters_; }
  // Frames held now (accepted, not yet fused, replaced or aged out).
  size_t HeldFrames() const {
    size_t n = 0;
    for (const auto& [id, s] : senders_) n += s.frames.size();
    return n;
  }
  const WindowOptions& options() const { return o_; }

 private:
  static constexpr size_t kMaxPerSender = 4;
  struct Held {
    WindowEntry<T> entry;
    bool late_counted = false;
  };
  struct Sender {
    bool seen = false;
    uint64_t newest_seq = 0;
    std::vector<Held> frames;  // seq order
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
