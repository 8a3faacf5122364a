#include "cli/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace v2v::cli {

ProgressBar::ProgressBar(std::string label, int total)
    : label_(std::move(label)), total_(std::max(1, total)), tty_(::isatty(2) != 0),
      start_(std::chrono::steady_clock::now()) {}

void ProgressBar::Update(int done, int total) {
  if (total > 0) total_ = total;
  const double frac = std::clamp(static_cast<double>(done) / total_, 0.0, 1.0);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  // No rate until a second has passed: the bar often starts with the first item's report,
  // and 1 item in microseconds is not a rate.
  char speed[64] = "-- /s, ETA --";
  if (elapsed >= 1.0 && done > 0) {
    const double rate = done / elapsed;
    std::snprintf(speed, sizeof speed, "%.1f/s, ETA %.0fs", rate, (total_ - done) / rate);
  }
  if (tty_) {
    const int width = 30, fill = static_cast<int>(frac * width);
    std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d  %s ", label_.c_str(), fill, "##############################", width - fill, "",
                 done, total_, speed);
    std::fflush(stderr);
  } else {
    const int decile = static_cast<int>(frac * 10);
    if (decile != last_decile_) {
      last_decile_ = decile;
      std::fprintf(stderr, "%s: %d/%d (%.0f %%), %s\n", label_.c_str(), done, total_, 100 * frac, speed);
    }
  }
}

void ProgressBar::Finish() {
  if (finished_) return;
  finished_ = true;
  if (tty_) std::fprintf(stderr, "\n");
}

void StagedProgress::Update(const std::string& stage, int done, int total) {
  if (!bar_ || stage != stage_) {
    if (bar_) bar_->Finish();
    bar_ = std::make_unique<ProgressBar>(stage, total);
    stage_ = stage;
  }
  bar_->Update(done, total);
}

void StagedProgress::Finish() {
  if (bar_) bar_->Finish();
}

}  // namespace v2v::cli
