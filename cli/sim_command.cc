// `v2v sim ...`: generate, inspect and export V2V-Sim data.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/setting_options.h"
#include "core/atomic_file.h"
#include "sim/bev_render.h"
#include "sim/dataset.h"
#include "sim/dataset_stats.h"
#include "sim/frame_export.h"
#include "vehicle/experiment_config.h"
#include "vehicle/sweep_recording.h"

namespace v2v::cli {

vehicle::ExperimentConfig LoadConfigOrThrow(const GlobalOptions& g) {
  auto c = vehicle::LoadExperimentConfig(g.config_path);
  Check(c.status());
  return *c;
}

void AddSplitOption(CLI::App* cmd, sim::Split& split) {
  cmd->add_option_function<std::string>(
         "--split", [&split](const std::string& name) { split = sim::ParseSplit(name).value(); },
         "train, val, test (development) or test2 (held out: score once per frozen recipe); default " + std::string(sim::SplitName(split)))
      ->check(CLI::IsMember({"train", "val", "test", "test2"}));
}

void AddSimCommand(CLI::App& app, const GlobalOptions& g) {
  CLI::App* simcmd = app.add_subcommand("sim", "V2V-Sim: procedural multi-vehicle LiDAR scenes");
  simcmd->require_subcommand(1);

  {
    auto* cmd = simcmd->add_subcommand("index", "generate a split's snippets and write the sample index (JSON)");
    auto split = std::make_shared<sim::Split>(sim::Split::kTest);
    auto snippets = std::make_shared<int>(-1);
    auto out = std::make_shared<std::string>();
    AddSplitOption(cmd, *split);
    cmd->add_option("--snippets", *snippets, "at most this many snippets (default: the whole split)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--out", *out, "index file to write")->required();
    cmd->callback([&g, split, snippets, out] {
      const sim::SimConfig config = LoadConfigOrThrow(g).sim;
      ProgressBar bar("generating " + std::string(sim::SplitName(*split)));
      const sim::DatasetIndex index = sim::BuildIndex(config, *split, *snippets, [&](int d, int total) { bar.Update(d, total); });
      bar.Finish();
      Check(WriteFileAtomically(*out, sim::IndexToJson(index)));
      std::printf("wrote %s: %d snippets, %zu samples\n", out->c_str(), index.snippets, index.samples.size());
    });
  }
  {
    auto* cmd = simcmd->add_subcommand("render", "write a BEV picture (PNG) of one frame: ego-only vs all SDVs");
    auto a = std::make_shared<sim::SdvFrameOptions>();
    auto out = std::make_shared<std::string>("bev.png");
    auto single = std::make_shared<bool>(false);
    AddSettingOptions(cmd, sim::SdvFrameSettings(*a));
    cmd->add_option("--out", *out, "PNG file to write")->capture_default_str();
    cmd->add_flag("--single-panel", *single, "only the all-SDVs panel");
    cmd->callback([&g, a, out, single] {
      const sim::SdvFrame f = WithProgress("ray casting", [&](auto p) { return sim::CastSdvFrame(LoadConfigOrThrow(g).sim, *a, p); });
      sim::BevRenderOptions o;
      o.both_panels = !*single;
      Check(sim::RenderBevPng(f.scene, f.frame, f.sweeps, *out, o));
      std::printf("wrote %s (seed %llu, frame %d, %zu SDVs)\n", out->c_str(), static_cast<unsigned long long>(f.scene.seed), f.frame,
                  f.sdvs.size());
    });
  }
  {
    auto* cmd = simcmd->add_subcommand("stats", "candidates per sample and LiDAR visibility of objects");
    auto o = std::make_shared<sim::DatasetStatsOptions>();
    auto json_out = std::make_shared<std::string>();
    o->split = sim::Split::kVal;
    AddSplitOption(cmd, o->split);
    AddSettingOptions(cmd, sim::DatasetStatsSettings(*o));
    cmd->add_option("--json", *json_out, "also write the statistics as JSON");
    cmd->callback([&g, o, json_out] {
      const sim::SimConfig config = LoadConfigOrThrow(g).sim;
      ProgressBar bar("stats " + std::string(sim::SplitName(o->split)));
      const sim::DatasetStats st = sim::ComputeDatasetStats(config, *o, [&](int d, int total) { bar.Update(d, total); });
      bar.Finish();
      std::cout << sim::DatasetStatsTable(st);
      if (!json_out->empty()) Check(WriteFileAtomically(*json_out, sim::DatasetStatsToJson(st)));
    });
  }
  {
    auto* cmd = simcmd->add_subcommand("export", "write every SDV's sweep of one frame as PCD plus labels.json");
    auto a = std::make_shared<sim::SdvFrameOptions>();
    auto out = std::make_shared<std::string>();
    AddSettingOptions(cmd, sim::SdvFrameSettings(*a));
    cmd->add_option("--out", *out, "directory to create (must not exist or be empty)")->required();
    cmd->callback([&g, a, out] {
      const sim::SdvFrame f = WithProgress("ray casting", [&](auto p) { return sim::CastAndExportFrame(LoadConfigOrThrow(g).sim, *a, *out, p); });
      std::printf("wrote %zu sweeps (PCD) and labels.json to %s\n", f.sweeps.size(), std::filesystem::absolute(*out).c_str());
    });
  }
  {
    auto* cmd = simcmd->add_subcommand("record-sweeps", "write one SDV's sweeps and poses as a sweep recording (PCD files + "
                                                        "sweeps.txt) that `v2v node --sensor recording` replays or a DDS program publishes");
    auto a = std::make_shared<vehicle::SimSweepRecordingRequest>();
    AddSettingOptions(cmd, vehicle::SimSweepRecordingSettings(*a));
    cmd->get_option("--id")->required();
    cmd->get_option("--out")->required();
    cmd->callback([&g, a] {
      const auto r = WithProgress("record vehicle " + std::to_string(a->id), [&](auto progress) {
        return vehicle::RecordSimSweepsTo(LoadConfigOrThrow(g).sim, *a, progress);
      });
      std::printf("wrote %zu sweeps of vehicle %d (frames %d..%d, scheduled from %d) to %s/sweeps.txt\n", r.sweeps.size(), a->id,
                  a->first_frame - a->past, a->first_frame + a->frames - 1, a->first_frame, a->out.c_str());
    });
  }
  {
    auto* cmd = simcmd->add_subcommand("config", "print the resolved config, sim and perception sections (defaults merged with --config)");
    cmd->callback([&g] { std::cout << vehicle::ExperimentConfigToJson(LoadConfigOrThrow(g)) << "\n"; });
  }
}

}  // namespace v2v::cli
