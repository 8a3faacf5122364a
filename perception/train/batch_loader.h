// The training data stream shared by every training stage: BEV batches (with detection
// and forecast targets) drawn from the train split in a deterministic order, built on a
// background thread. Sample i is a pure function of (seed, i): snippet, frame and viewpoint
// SDV come from hashing, so a resumed run sees exactly the samples an uninterrupted one would.
// Each batch mixes four snippets. Torch in this header: include only from training .cc files.
#pragma once

#include <torch/torch.h>

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/status.h"
#include "perception/bev_grid.h"
#include "sim/lidar.h"
#include "sim/scene.h"
#include "sim/sim_config.h"

namespace v2v::perception {

struct Batch {
  torch::Tensor bev, cls, box, fcst;
};

// Restricts the stream (tests): 0 = no limit.
struct SamplePool {
  int snippets = 0;                     // only the first this many train snippets
  int frames = 0;                       // only the first this many of frames 5, 15, ..., 245
  bool recording_vehicle_only = false;  // the snippet's recording vehicle as the viewpoint
};

class BatchLoader {
 public:
  // Starts producing batches from sample index first_sample.
  BatchLoader(const sim::SimConfig& c, const BevGrid& g, uint64_t seed, int batch, int64_t first_sample,
              const SamplePool& pool = {});
  ~BatchLoader();
  Batch Next();

 private:
  void Run();
  const sim::SimConfig& c_;
  const BevGrid& g_;
  uint64_t seed_;
  int batch_;
  SamplePool pool_;
  int64_t next_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Batch> queue_;
  bool stop_ = false;
  std::thread worker_;
};

// Writes via `save` to path + ".tmp", then renames: a checkpoint is never half-written.
Status SaveAtomically(const std::function<void(const std::string&)>& save, const std::string& path);

}  // namespace v2v::perception
