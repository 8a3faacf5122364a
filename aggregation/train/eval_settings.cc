#include "aggregation/train/eval_settings.h"

#include "aggregation/method_settings.h"

namespace v2v::aggregation {

std::vector<Setting> FusionScenarioSettings(FusionEvalOptions& o) {
  return {
      Setting("sdv_share", "--sdv-share", "share of the candidate vehicles that are SDVs", &o.sdv_share).Range(0, 1),
      Setting("max_senders", "--max-senders", "at most this many senders per receiver", &o.max_senders).Range(0, 15),
      Setting("delay_max_s", "--delay", "senders' sweeps start U(0, this) s before the receiver's", &o.delay_max_s).Range(0, 0.5),
      Setting("pose_sigma_m", "--pose-noise", "Gaussian sigma (m, per axis) on the senders' reported positions", &o.pose_sigma_m)
          .Range(0, 5),
      Setting("heading_sigma_deg", "--heading-noise", "von Mises sigma (degrees) on the senders' reported headings", &o.heading_sigma_deg)
          .Range(0, 45),
      Setting("bootstrap_resamples", "--bootstrap",
              "paired bootstrap resamples over frames for the 95 % intervals of each fusion method against each baseline (0: none)",
              &o.bootstrap_resamples)
          .Range(0, 100000),
  };
}

std::vector<Setting> FusionEvalSettings(FusionEvalOptions& o) {
  std::vector<Setting> s = {
      Setting("snippets", "--snippets", "snippets to evaluate", &o.snippets).Range(1, 1e6),
      Setting("frame_stride", "--frame-stride", "frames between evaluated samples", &o.frame_stride).Range(1, 1e6),
      Setting("seed", nullptr, "the scenario's random draws (SDVs, delays, noise)", &o.seed),
      Setting("threads", "--threads", "threads", &o.threads).Range(1, 64),
      Setting("calibrate_int8", "--calibrate-int8",
              "measure the activation ranges of the one --method's output network on these frames (float32; choose val) "
              "and write them here for --precision int8: beside its weights, e.g. deploy/models/delay/model.int8.json",
              &o.calibrate_int8),
  };
  return JoinSettings(JoinSettings(std::move(s), FusionScenarioSettings(o)), MethodSettings(o));
}

}  // namespace v2v::aggregation
