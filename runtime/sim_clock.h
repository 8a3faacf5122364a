// SimClock: the fleet's one clock. Sim time 0 is a wall-clock epoch shared by every node
// (sent by the launcher); `time_scale` sim seconds pass per wall second, so a fleet can
// run in slow motion when the host cannot keep up. All runtime timing is in sim ns.
#pragma once

#include <chrono>
#include <cstdint>
#include <thread>

namespace v2v::runtime {

class SimClock {
 public:
  SimClock(int64_t epoch_unix_ns, double time_scale) : epoch_(epoch_unix_ns), scale_(time_scale) {}

  static int64_t WallNowNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
  int64_t epoch_unix_ns() const { return epoch_; }
  double time_scale() const { return scale_; }

  int64_t SimFromWall(int64_t wall_ns) const { return static_cast<int64_t>(static_cast<double>(wall_ns - epoch_) * scale_); }
  int64_t WallFromSim(int64_t sim_ns) const { return epoch_ + static_cast<int64_t>(static_cast<double>(sim_ns) / scale_); }
  int64_t NowNs() const { return SimFromWall(WallNowNs()); }

  // Sleeps until sim time `sim_ns` (returns at once if it has passed).
  void SleepUntil(int64_t sim_ns) const {
    const int64_t wait = WallFromSim(sim_ns) - WallNowNs();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
  }

 private:
  int64_t epoch_;
  double scale_;
};

}  // namespace v2v::runtime
