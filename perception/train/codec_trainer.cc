#include "perception/train/codec_trainer.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "compression/learned/codec_export.h"
#include "compression/learned/hyperprior_net.h"
#include "perception/pnp_net.h"
#include "perception/train/batch_loader.h"
#include "perception/train/checkpoint.h"
#include "perception/train/training_loop.h"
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
  hc.context = o.context ? 1 : 0;
  compression::HyperpriorNet net(hc);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.lr));
  const TrainingLoopOptions lo = LoopOptionsOf(o, opt);
  int step = 0;
  if (!o.init.empty() && !(o.resume && fs::exists(fs::path(o.out_dir) / "checkpoint.pt"))) {
    try {
      torch::serialize::InputArchive in;
      in.load_from(ResolveModelPath(o.init));
      bool init_has_context = false;
      torch::Tensor probe;
      if (o.context) init_has_context = in.try_read("cx.weight", probe);
      if (!o.context || init_has_context) {
        net->load(in);
      } else {
        // A codec without the context: load it as such, copy every parameter, keep c_x at zero.
        compression::HyperpriorConfig plain = hc;
        plain.context = 0;
        compression::HyperpriorNet base(plain);
        base->load(in);
        torch::NoGradGuard no_grad;
        const auto mine = net->named_parameters();
        for (const auto& p : base->named_parameters()) mine[p.key()].copy_(p.value());
      }
    } catch (const std::exception& e) {
      return DataLossError("cannot initialise the codec from " + o.init + ": " + std::string(e.what()).substr(0, 300));
    }
  }
  const std::string ckpt = (fs::path(o.out_dir) / "checkpoint.pt").string();
  if (o.resume && fs::exists(ckpt)) {
    V2V_ASSIGN_OR_RETURN(step, LoadCheckpoint(*net, opt, ckpt));
  }
  BatchLoader loader(c, g, o.seed, o.batch, static_cast<int64_t>(step) * o.batch, SamplePool{o.pool_snippets});
  net->train();
  const int start_step = step;
  double ema_bytes = 0, ema_mse = 0, task_value = 0;
  V2V_ASSIGN_OR_RETURN(
      const TrainingLoopResult loop,
      RunTrainingLoop(
          lo, opt, step,
          [&](int at, double lr_scale) -> StatusOr<TrainingStep> {
            // The quantisation noise of step k depends on (seed, k) only, so a resumed run draws
            // the same noise an uninterrupted one would.
            torch::manual_seed(o.seed * 1000003ull + static_cast<uint64_t>(at));
            Batch b = loader.Next();
            torch::Tensor z;
            {
              torch::NoGradGuard ng;
              z = frozen->backbone->forward(b.bev);
            }
            const auto out = net->forward(z, true, o.budget_bytes);
            const double elements = static_cast<double>(z[0].numel());
            const torch::Tensor bits = (out.bits_y + out.bits_w).mean();
            const torch::Tensor rate = bits / elements;
            torch::Tensor weight = torch::ones_like(b.cls);
            if (o.object_weight != 1.0) weight = 1.0 + (o.object_weight - 1.0) * torch::max_pool2d(b.cls, 3, 1, 1);
            const torch::Tensor mse =
                ((out.z_hat - z).pow(2) * weight).mean() / torch::clamp_min((z.pow(2) * weight).mean(), 1e-6);
            torch::Tensor task = torch::zeros({});
            if (o.task_weight > 0) task = PnpLoss(frozen->head->forward(out.z_hat), b.cls, b.box, b.fcst).total;
            const torch::Tensor loss = rate + o.lambda * (mse + o.task_weight * task);
            opt.zero_grad();
            loss.backward();
            torch::nn::utils::clip_grad_norm_(net->parameters(), 5.0);
            opt.step();
            task_value = task.item<double>();
            const double bytes = bits.item<double>() / 8.0, m = mse.item<double>();
            const bool first = at == start_step;
            ema_bytes = first ? bytes : 0.95 * ema_bytes + 0.05 * bytes;
            ema_mse = first ? m : 0.95 * ema_mse + 0.05 * m;
            return TrainingStep{loss.item<double>(),
                                {{"bytes_per_message", bytes}, {"rel_mse", m}, {"task", task_value}, {"lr", o.lr * lr_scale}}};
          },
          [&](const TrainingTick& t) {
            if (progress) progress({t.step, t.total, t.loss_ema, ema_bytes, ema_mse, task_value, t.samples_per_s, t.elapsed_s});
          },
          [&](int at) { return SaveCheckpoint(*net, opt, at, ckpt); }));
  V2V_RETURN_IF_ERROR(SaveCheckpoint(*net, opt, loop.steps_done, ckpt));
  net->eval();
  V2V_RETURN_IF_ERROR(SaveAtomically(
      [&](const std::string& p) {
        const Status s = compression::ExportLearnedCodec(net, p);
        if (!s.ok()) throw std::runtime_error(s.message());
      },
      (fs::path(o.out_dir) / "model.pt").string()));
  CodecTrainResult r;
  r.steps_done = loop.steps_done;
  r.finished = loop.finished;
  r.final_loss = loop.loss_ema;
  r.bytes_per_message = ema_bytes;
  r.rel_mse = ema_mse;
  r.seconds = loop.seconds;
  return r;
}

}  // namespace v2v::perception
