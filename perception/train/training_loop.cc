#include "perception/train/training_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>

namespace v2v::perception {

std::vector<double> GroupRates(torch::optim::Optimizer& opt) {
  std::vector<double> rates;
  for (auto& group : opt.param_groups()) rates.push_back(group.options().get_lr());
  return rates;
}

TrainingLoopOptions LoopOptionsOf(const TrainRunOptions& o, torch::optim::Optimizer& opt) {
  return {o.steps, o.batch, o.time_budget_s, o.max_steps_this_run, o.checkpoint_every,
          o.out_dir.empty() ? std::string() : o.out_dir + "/train_log.jsonl", GroupRates(opt)};
}

StatusOr<TrainingLoopResult> RunTrainingLoop(const TrainingLoopOptions& o, torch::optim::Optimizer& opt, int start_step,
                                             const std::function<StatusOr<TrainingStep>(int step, double lr_scale)>& one_step,
                                             const std::function<void(const TrainingTick&)>& on_step,
                                             const std::function<Status(int step)>& checkpoint) {
  if (o.base_lr.size() != opt.param_groups().size()) return InternalError("training loop: one base rate per parameter group");
  if (o.checkpoint_every < 1 || o.steps < 1 || o.batch < 1)
    return InvalidArgumentError("training loop: steps, batch and checkpoint_every must be >= 1");
  std::ofstream log;
  if (!o.log_path.empty()) log.open(o.log_path, std::ios::app);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  TrainingLoopResult r;
  int step = start_step;
  while (step < o.steps) {
    if (o.time_budget_s > 0 && elapsed() > o.time_budget_s) break;
    if (o.max_steps_this_run > 0 && step - start_step >= o.max_steps_this_run) break;
    // Cosine decay to 5 % of the initial rate.
    const double scale = 0.05 + 0.95 * 0.5 * (1 + std::cos(3.14159265358979 * step / o.steps));
    for (size_t k = 0; k < opt.param_groups().size(); ++k) opt.param_groups()[k].options().set_lr(o.base_lr[k] * scale);
    V2V_ASSIGN_OR_RETURN(TrainingStep s, one_step(step, scale));
    ++step;
    r.loss_ema = step == start_step + 1 ? s.loss : 0.95 * r.loss_ema + 0.05 * s.loss;
    const double el = elapsed();
    const TrainingTick tick{step, o.steps, r.loss_ema, (step - start_step) * o.batch / std::max(el, 1e-9), el};
    if (on_step) on_step(tick);
    if (step % 10 == 0 && log) {
      nlohmann::json line = std::move(s.log);
      line["step"] = step;
      line["loss"] = s.loss;
      line["loss_ema"] = r.loss_ema;
      line["samples_per_s"] = tick.samples_per_s;
      line["elapsed_s"] = el;
      log << line.dump() << "\n";
      log.flush();
    }
    if (step % o.checkpoint_every == 0) V2V_RETURN_IF_ERROR(checkpoint(step));
  }
  r.steps_done = step;
  r.finished = step >= o.steps;
  r.seconds = elapsed();
  return r;
}

}  // namespace v2v::perception
