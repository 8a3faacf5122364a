#include "perception/train/codec_trainer.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "compression/learned/codec_export.h"
#include "compression/learned/hyperprior_net.h"
#include "perception/pnp_net.h"
#include "perception/train/batch_loader.h"
#include "perception/train/checkpoint.h"
#include "core/model_paths.h"

namespace v2v::perception {

namespace fs = std::filesystem;

StatusOr<CodecTrainResult> TrainCodec(const sim::SimConfig& c, const BevGrid& g, const CodecTrainOptions& o,
                                      const std::function<void(const CodecTrainProgress&)>& progress) {
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return IoError("cannot create " + o.out_dir + ": " + ec.message());
  at::set_num_threads(o.threads);
  torch::manual_seed(o.seed);
  V2V_ASSIGN_OR_RETURN(PnpNet frozen, LoadPnpNet(o.backbone_weights, g, o.z_channels));
  for (auto& p : frozen->parameters()) p.set_requires_grad(false);
  compression::HyperpriorConfig hc;
  hc.z_channels = o.z_channels;
  hc.y_channels = o.y_channels;
  hc.w_channels = o.w_channels;
  compression::HyperpriorNet net(hc);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.lr));
  int step = 0;
  if (!o.init.empty() && !(o.resume && fs::exists(fs::path(o.out_dir) / "checkpoint.pt"))) {
    try {
      torch::serialize::InputArchive in;
      in.load_from(ResolveModelPath(o.init));
      net->load(in);
    } catch (const std::exception& e) {
      return DataLossError("cannot initialise the codec from " + o.init + ": " + std::string(e.what()).substr(0, 300));
    }
  }
  const std::string ckpt = (fs::path(o.out_dir) / "checkpoint.pt").string();
  if (o.resume && fs::exists(ckpt)) {
    V2V_ASSIGN_OR_RETURN(step, LoadCheckpoint(*net, opt, ckpt));
  }
  auto save_checkpoint = [&]() -> Status { return SaveCheckpoint(*net, opt, step, ckpt); };
  std::ofstream log(fs::path(o.out_dir) / "train_log.jsonl", std::ios::app);
  BatchLoader loader(c, g, o.seed, o.batch, static_cast<int64_t>(step) * o.batch, SamplePool{o.pool_snippets});
  net->train();
  const auto t0 = std::chrono::steady_clock::now();
  const int start_step = step;
  double ema = 0, ema_bytes = 0, ema_mse = 0;
  while (step < o.steps) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.time_budget_s > 0 && elapsed > o.time_budget_s) break;
    if (o.max_steps_this_run > 0 && step - start_step >= o.max_steps_this_run) break;
    const double lr = o.lr * (0.05 + 0.95 * 0.5 * (1 + std::cos(3.14159265358979 * step / o.steps)));
    for (auto& group : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    // The quantisation noise of step k depends on (seed, k) only, so a resumed run draws the
    // same noise an uninterrupted one would.
    torch::manual_seed(o.seed * 1000003ull + static_cast<uint64_t>(step));
    Batch b = loader.Next();
    torch::Tensor z;
    {
      torch::NoGradGuard ng;
      z = frozen->backbone->forward(b.bev);
    }
    const auto out = net->forward(z, true);
    const double elements = static_cast<double>(z[0].numel());
    const torch::Tensor bits = (out.bits_y + out.bits_w).mean();
    const torch::Tensor rate = bits / elements;
    torch::Tensor weight = torch::ones_like(b.cls);
    if (o.object_weight != 1.0)
      weight = 1.0 + (o.object_weight - 1.0) * torch::max_pool2d(b.cls, 3, 1, 1);
    const torch::Tensor mse = ((out.z_hat - z).pow(2) * weight).mean() / torch::clamp_min((z.pow(2) * weight).mean(), 1e-6);
    torch::Tensor task = torch::zeros({});
    if (o.task_weight > 0) task = PnpLoss(frozen->head->forward(out.z_hat), b.cls, b.box, b.fcst).total;
    const torch::Tensor loss = rate + o.lambda * (mse + o.task_weight * task);
    opt.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(net->parameters(), 5.0);
    opt.step();
    ++step;
    const double task_value = task.item<double>();
    const double l = loss.item<double>(), bytes = bits.item<double>() / 8.0, m = mse.item<double>();
    const bool first = step == start_step + 1;
    ema = first ? l : 0.95 * ema + 0.05 * l;
    ema_bytes = first ? bytes : 0.95 * ema_bytes + 0.05 * bytes;
    ema_mse = first ? m : 0.95 * ema_mse + 0.05 * m;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CodecTrainProgress p{step, o.steps, ema, ema_bytes, ema_mse, task_value, (step - start_step) * o.batch / std::max(el, 1e-9), el};
    if (progress) progress(p);
    if (step % 10 == 0 && log) {
      log << nlohmann::json{{"step", step}, {"loss", l}, {"bytes_per_message", bytes}, {"rel_mse", m}, {"task", task_value}, {"lr", lr},
                            {"samples_per_s", p.samples_per_s}, {"elapsed_s", el}}
                 .dump()
          << "\n";
      log.flush();
    }
    if (step % o.checkpoint_every == 0) V2V_RETURN_IF_ERROR(save_checkpoint());
  }
  V2V_RETURN_IF_ERROR(save_checkpoint());
  net->eval();
  V2V_RETURN_IF_ERROR(SaveAtomically(
      [&](const std::string& p) {
        const Status s = compression::ExportLearnedCodec(net, p);
        if (!s.ok()) throw std::runtime_error(s.message());
      },
      (fs::path(o.out_dir) / "model.pt").string()));
  CodecTrainResult r;
  r.steps_done = step;
  r.finished = step >= o.steps;
  r.final_loss = ema;
  r.bytes_per_message = ema_bytes;
  r.rel_mse = ema_mse;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace v2v::perception
