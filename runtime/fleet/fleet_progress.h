// FleetProgress: where a running fleet stands, read from the nodes' metrics files as they
// grow (one JSON line per sweep, runtime/node/vehicle_node.h), so that a long run shows sim
// time, sweeps done, fused frames per sweep and late sweeps while it runs, not only at the
// end. Reads only complete new lines; a node that has not started or a torn last line is
// simply not counted yet. Torch- and DDS-free.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace v2v::runtime {

struct FleetProgress {
  double sim_s = 0;              // the furthest sweep start any node has reached
  uint64_t sweeps_done = 0, sweeps_total = 0;
  double fused_per_sweep = 0;    // over the sweeps done
  uint64_t late_sweeps = 0;      // sweeps whose deadline ran more than the miss tolerance late
  double elapsed_s = 0, eta_s = -1;  // wall time since the first sweep; remaining at this pace (-1: unknown)
};

class FleetProgressTracker {
 public:
  // `metrics_paths`: each node's metrics file; `sweeps_total`: nodes x frames;
  // `late_ms`: the nodes' miss tolerance, in sim ms.
  FleetProgressTracker(std::vector<std::string> metrics_paths, uint64_t sweeps_total, double late_ms);
  // Reads what the nodes appended since the last call; `elapsed_s` is the run's wall time.
  FleetProgress Poll(double elapsed_s);

 private:
  struct Followed {
    std::string path;
    uint64_t offset = 0;
  };
  std::vector<Followed> files_;
  FleetProgress p_;
  uint64_t fused_ = 0;
  double late_ms_;
  double first_sweep_elapsed_s_ = -1;
};

// "sim 4.2 s | sweeps 210/1000 (21 %) | fused/sweep 1.31 | late sweeps 3 | ETA 1m05s".
std::string ToString(const FleetProgress& p);

}  // namespace v2v::runtime
