// `v2v replay`: a fleet's recorded DDS traffic (`v2v fleet --record DIR`) republished onto DDS
// at its recorded timing, for a fresh receiver or a foreign DDS program (runtime/record/replay_run.h).
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/setting_options.h"
#include "runtime/record/replay_run.h"

namespace v2v::cli {

void AddReplayCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("replay", "republish recorded DDS samples (MCAP from `v2v fleet --record`) onto DDS at their "
                                           "recorded timing, for a fresh receiver or another DDS program");
  auto r = std::make_shared<runtime::ReplayRequest>();
  cmd->add_option("files", r->files, "MCAP recordings (e.g. DIR/vehicle_*.mcap)")->required()->check(CLI::ExistingFile);
  AddSettingOptions(cmd, runtime::ReplaySettings(*r));
  cmd->callback([r, cmd] {
    r->retopic = cmd->count("--topic-suffix") > 0;
    StagedProgress bar;
    runtime::ReplayRunCallbacks cb;
    cb.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    cb.progress = [&](uint64_t done, uint64_t total) { bar.Update("replay", static_cast<int>(done), static_cast<int>(total)); };
    auto result = runtime::RunReplay(*r, StopOnSignals(), cb);
    bar.Finish();
    Check(result.status());
    std::printf("%s\n", result->report_json.c_str());
    if (result->publish_errors > 0) throw CommandError("replay: " + std::to_string(result->publish_errors) + " samples failed to publish");
  });
}

}  // namespace v2v::cli
