// A progress bar on stderr for long commands: redrawn in place on a terminal, one line per
// 10 % otherwise (so CI logs stay short). Shows done/total, rate and ETA.
#pragma once

#include <chrono>
#include <string>

namespace v2v::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, int total);
  void Update(int done);
  void Finish();

 private:
  std::string label_;
  int total_;
  int last_decile_ = -1;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace v2v::cli
