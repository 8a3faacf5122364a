#include "aggregation/train/train_stage.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <filesystem>

#include "aggregation/train/train_settings.h"
#include "core/atomic_file.h"
#include "core/model_paths.h"
#include "core/setting_json.h"

namespace v2v::aggregation {
namespace {

std::string OutDir(const TrainStageRequest& r) { return r.out_dir.empty() ? "deploy/models/" + r.stage : r.out_dir; }

// The shared options over a stage's own defaults (0: keep the default).
void ApplyShared(const TrainStageRequest& r, perception::TrainRunOptions& o) {
  o.out_dir = OutDir(r);
  if (r.steps > 0) o.steps = r.steps;
  if (r.batch > 0) o.batch = r.batch;
  if (r.lr > 0) o.lr = r.lr;
  if (r.seed != 0) o.seed = r.seed;
  o.threads = r.threads;
  o.checkpoint_every = r.checkpoint_every;
  o.resume = r.resume;
  o.time_budget_s = r.time_budget_min * 60.0;
  o.max_steps_this_run = r.stop_after_steps;
}

Status NeedFile(const std::string& what, const std::string& path) {
  if (path.empty() || std::filesystem::exists(ResolveModelPath(path))) return Status::Ok();
  return NotFoundError(what + " not found: " + path);
}

__attribute__((format(printf, 1, 2))) std::string Line(const char* fmt, ...) {
  char b[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(b, sizeof b, fmt, args);
  va_end(args);
  return b;
}

}  // namespace

perception::TrainOptions PretrainOptionsOf(const TrainStageRequest& r) {
  perception::TrainOptions o;
  ApplyShared(r, o);
  o.init = r.init;
  o.box_beta = r.fusion.box_beta;
  return o;
}

perception::CodecTrainOptions CodecOptionsOf(const TrainStageRequest& r) {
  perception::CodecTrainOptions o = r.codec;
  ApplyShared(r, o);
  o.backbone_weights = r.backbone;
  o.init = r.init;
  return o;
}

FusionTrainOptions FusionOptionsOf(const TrainStageRequest& r) {
  FusionTrainOptions o = r.fusion;
  ApplyShared(r, o);
  o.stage = r.stage;
  o.backbone_weights = r.backbone;
  o.init = r.init;
  o.sender_codec_budget = static_cast<int>(r.codec.budget_bytes);
  if (o.init.empty() && r.stage == "joint") o.init = "deploy/models/v2vnet_long3/model.pt";  // the shipped chain
  if (o.init.empty() && r.stage == "delay") o.init = "deploy/models/sparse_aware/model.pt";
  o.checkpoint_every = std::min(r.checkpoint_every, 50);
  return o;
}

namespace {

StatusOr<std::string> RunStage(const sim::SimConfig& c, const perception::BevGrid& g, const TrainStageRequest& r,
                               const std::function<void(const TrainStageProgress&)>& progress) {
  auto report = [&](TrainStageProgress p) {
    if (progress) progress(p);
  };
  const std::string dir = OutDir(r);
  if (r.stage == "pretrain") {
    const perception::TrainOptions o = PretrainOptionsOf(r);
    V2V_RETURN_IF_ERROR(NeedFile("--init", o.init));
    V2V_ASSIGN_OR_RETURN(const perception::TrainResult t, perception::TrainPretrain(c, g, o, [&](const perception::TrainProgress& p) {
      if (p.step % 5 != 0 && p.step != p.total) return;
      report({"train pretrain", p.step, p.total,
              p.step % 100 == 0 ? Line("step %d loss %.4f (cls %.4f box %.4f forecast %.4f) %.1f samples/s", p.step, p.loss, p.cls,
                                       p.box, p.forecast, p.samples_per_s)
                                : ""});
    }));
    return Line("%s after %d steps (%.0f s), loss %.4f; weights: %s/model.pt", t.finished ? "finished" : "stopped by the time budget",
                t.steps_done, t.seconds, t.final_loss, dir.c_str());
  }
  if (r.stage == "codec") {
    const perception::CodecTrainOptions o = CodecOptionsOf(r);
    V2V_RETURN_IF_ERROR(NeedFile("backbone weights", o.backbone_weights));
    V2V_ASSIGN_OR_RETURN(const perception::CodecTrainResult t, perception::TrainCodec(c, g, o, [&](const perception::CodecTrainProgress& p) {
      if (p.step % 5 != 0 && p.step != p.total) return;
      report({"train codec", p.step, p.total,
              p.step % 100 == 0 ? Line("step %d loss %.4f (%.0f bytes/message, relative MSE %.4f, task %.4f) %.1f samples/s", p.step,
                                       p.loss, p.bytes_per_message, p.rel_mse, p.task, p.samples_per_s)
                                : ""});
    }));
    return Line("%s after %d steps (%.0f s): %.0f bytes/message (estimated), relative MSE %.4f; model: %s/model.pt",
                t.finished ? "finished" : "stopped by the time budget", t.steps_done, t.seconds, t.bytes_per_message, t.rel_mse,
                dir.c_str());
  }
  if (std::find(kTrainStages.begin(), kTrainStages.end(), r.stage) == kTrainStages.end())
    return InvalidArgumentError("unknown training stage '" + r.stage + "' (pretrain, codec, v2vnet, joint, delay, lidar)");
  const FusionTrainOptions o = FusionOptionsOf(r);
  V2V_RETURN_IF_ERROR(NeedFile("backbone weights", o.backbone_weights));
  if (o.backbone_weights.empty()) return InvalidArgumentError("the " + r.stage + " stage needs backbone weights");
  V2V_RETURN_IF_ERROR(NeedFile("--init model", o.init));
  V2V_RETURN_IF_ERROR(NeedFile("--sender-codec", o.sender_codec));
  V2V_ASSIGN_OR_RETURN(const FusionTrainResult t, TrainFusion(c, g, o, [&](const FusionTrainProgress& p) {
    if (p.phase == "cache") {
      report({"cache examples", p.done, p.total, ""});
      return;
    }
    report({"train " + r.stage, p.done, p.total,
            p.done % 100 == 0 ? Line("step %d loss %.4f %.1f samples/s", p.done, p.loss, p.samples_per_s) : ""});
  }));
  return Line("%s after %d steps (%.0f s training, %.0f s building %d examples, %.2f senders each); loss %.4f; model: %s/model.pt",
              t.finished ? "finished" : "stopped (budget or --stop-after-steps)", t.steps_done, t.seconds, t.cache_seconds,
              t.cache_examples, t.mean_senders, t.final_loss, dir.c_str());
}

}  // namespace

StatusOr<std::string> RunTrainStage(const sim::SimConfig& c, const perception::BevGrid& g, const TrainStageRequest& request,
                                    const std::function<void(const TrainStageProgress&)>& progress) {
  TrainStageRequest r = request;  // the settings bind mutable fields
  const std::vector<Setting> settings = TrainStageSettings(r);
  if (const std::string e = FirstSettingError(settings); !e.empty()) return InvalidArgumentError("train: " + e);
  V2V_ASSIGN_OR_RETURN(const std::string summary, RunStage(c, g, r, progress));
  // Beside the weights it made (or checkpointed): every setting of this run.
  V2V_RETURN_IF_ERROR(WriteFileAtomically(OutDir(r) + "/train_request.json", SettingsToJson(settings).dump(1) + "\n"));
  return summary;
}

}  // namespace v2v::aggregation
