// `v2v train`: one training stage (aggregation/train/train_stage.h).
#include <cstdio>
#include <memory>

#include "aggregation/train/train_settings.h"
#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/setting_options.h"

namespace v2v::cli {

void AddTrainCommand(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("train", "train on V2V-Sim, one stage of the shipped chain (--stage); the run's settings go to "
                                          "OUT/train_request.json beside its weights");
  auto r = std::make_shared<aggregation::TrainStageRequest>();
  AddSettingOptions(cmd, aggregation::TrainStageSettings(*r));
  cmd->callback([&g, r] {
    StagedProgress bar;
    const vehicle::ExperimentConfig c = LoadConfigOrThrow(g);
    auto summary = aggregation::RunTrainStage(c.sim, c.grid, *r, [&](const aggregation::TrainStageProgress& p) {
      bar.Update(p.phase, p.done, p.total);
      if (!p.line.empty()) std::fprintf(stderr, "%s\n", p.line.c_str());
    });
    bar.Finish();
    Check(summary.status());
    std::printf("%s\n", summary->c_str());
  });
}

}  // namespace v2v::cli
