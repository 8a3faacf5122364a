// A progress bar on stderr for long commands: redrawn in place on a terminal, one line per
// 10 % otherwise (so CI logs stay short). Shows done/total, rate and ETA.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <utility>

#include "cli/commands.h"

namespace v2v::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, int total = 1);
  // `total` > 0 replaces the total (work that reports "done of total" as it goes).
  void Update(int done, int total = 0);
  void Finish();

 private:
  std::string label_;
  int total_;
  int last_decile_ = -1;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
};

// Work in named stages, one bar each ("codec raw", then "draco 11 bits", ...): a new stage
// finishes the previous bar and starts its own.
class StagedProgress {
 public:
  void Update(const std::string& stage, int done, int total);
  void Finish();  // the current bar, if any

 private:
  std::unique_ptr<ProgressBar> bar_;
  std::string stage_;
};

// Runs `work(progress)` — a library call given a `void(int done, int total)` callback that
// returns StatusOr<T> — under a bar labelled `label`; returns the value or throws CommandError.
template <typename Work>
auto WithProgress(const std::string& label, Work&& work) {
  ProgressBar bar(label);
  auto r = work([&bar](int done, int total) { bar.Update(done, total); });
  bar.Finish();
  Check(r.status());
  return *std::move(r);
}

}  // namespace v2v::cli
