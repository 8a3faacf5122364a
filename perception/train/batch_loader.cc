#include "perception/train/batch_loader.h"

#include <cstring>
#include <filesystem>

#include "perception/targets.h"
#include "perception/train/sample_builder.h"
#include "sim/random.h"
#include "sim/sdv_selection.h"

namespace v2v::perception {
namespace {

constexpr int kSnippetsPerBatch = 4;

struct SampleSpec {
  uint64_t seed;
  int frame;
  int slot;
};

// Sample i: four snippets in flight (slots), 25 samples from each, then four new ones.
SampleSpec SpecFor(const sim::SimConfig& c, uint64_t seed, int64_t i, const SamplePool& pool) {
  sim::SplitRange r = c.dataset.train;
  if (pool.snippets > 0) r.count = std::min(r.count, pool.snippets);
  const int64_t per = pool.frames > 0 ? std::min(25, pool.frames) : 25;
  const int64_t block = i / (per * kSnippetsPerBatch);
  const int slot = static_cast<int>(i % kSnippetsPerBatch);
  const int64_t j = (i / kSnippetsPerBatch) % per;
  const uint64_t h = sim::HashSeed(seed, {static_cast<uint64_t>(block), static_cast<uint64_t>(slot)});
  const uint64_t snippet = r.first_seed + h % static_cast<uint64_t>(std::max(1, r.count));
  // Frames 5, 15, ..., 245 in a per-snippet permutation.
  const int64_t perm = (j * 7 + static_cast<int64_t>(h % 25)) % per;
  return {snippet, 5 + static_cast<int>(perm) * 10, slot};
}

}  // namespace

BatchLoader::BatchLoader(const sim::SimConfig& c, const BevGrid& g, uint64_t seed, int batch, int64_t first_sample,
                         const SamplePool& pool)
    : c_(c), g_(g), seed_(seed), batch_(batch), pool_(pool), next_(first_sample) {
  worker_ = std::thread([this] { Run(); });
}

BatchLoader::~BatchLoader() {
  {
    std::lock_guard<std::mutex> l(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

Batch BatchLoader::Next() {
  std::unique_lock<std::mutex> l(mu_);
  cv_.wait(l, [&] { return !queue_.empty(); });
  Batch b = std::move(queue_.front());
  queue_.pop_front();
  cv_.notify_all();
  return b;
}

void BatchLoader::Run() {
  std::map<int, std::pair<uint64_t, std::unique_ptr<sim::Scene>>> scenes;
  std::map<int, std::unique_ptr<sim::RayCaster>> casters;
  const int64_t plane = static_cast<int64_t>(g_.OutRows()) * g_.OutCols();
  while (true) {
    {
      std::unique_lock<std::mutex> l(mu_);
      cv_.wait(l, [&] { return stop_ || queue_.size() < 3; });
      if (stop_) return;
    }
    Batch b;
    b.bev = torch::zeros({batch_, g_.Channels(), g_.Rows(), g_.Cols()});
    b.cls = torch::zeros({batch_, 1, g_.OutRows(), g_.OutCols()});
    b.box = torch::zeros({batch_, kBoxValues, g_.OutRows(), g_.OutCols()});
    b.fcst = torch::zeros({batch_, kForecastValues, g_.OutRows(), g_.OutCols()});
    for (int k = 0; k < batch_; ++k) {
      const int64_t i = next_++;
      const SampleSpec s = SpecFor(c_, seed_, i, pool_);
      auto& entry = scenes[s.slot];
      if (!entry.second || entry.first != s.seed) {
        casters.erase(s.slot);
        entry = {s.seed, std::make_unique<sim::Scene>(sim::GenerateScene(c_, s.seed))};
        casters[s.slot] = std::make_unique<sim::RayCaster>(*entry.second);
      }
      const sim::Scene& scene = *entry.second;
      // The viewpoint: the recording vehicle or one of its candidates.
      std::vector<int> sdvs = sim::SelectSdvs(scene, s.frame, 1.0);
      const uint64_t pick = sim::HashSeed(seed_, {0xAB, static_cast<uint64_t>(i)});
      const int sdv = pool_.recording_vehicle_only ? scene.recording_actor : sdvs[pick % sdvs.size()];
      const BevSample sample = BuildSample(g_, scene, *casters[s.slot], sdv, s.frame, 1);
      std::memcpy(b.bev[k].data_ptr<float>(), sample.bev.data(), sample.bev.size() * sizeof(float));
      const CellTargets t = MakeTargets(g_, sample.objects);
      std::memcpy(b.cls[k].data_ptr<float>(), t.cls.data(), static_cast<size_t>(plane) * sizeof(float));
      std::memcpy(b.box[k].data_ptr<float>(), t.box.data(), t.box.size() * sizeof(float));
      std::memcpy(b.fcst[k].data_ptr<float>(), t.forecast.data(), t.forecast.size() * sizeof(float));
    }
    std::lock_guard<std::mutex> l(mu_);
    queue_.push_back(std::move(b));
    cv_.notify_all();
  }
}

Status SaveAtomically(const std::function<void(const std::string&)>& save, const std::string& path) {
  namespace fs = std::filesystem;
  const std::string tmp = path + ".tmp";
  try {
    save(tmp);
  } catch (const std::exception& e) {
    return IoError("cannot write " + path + ": " + e.what());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return IoError("cannot move " + tmp + " to " + path + ": " + ec.message());
  return Status::Ok();
}

}  // namespace v2v::perception
