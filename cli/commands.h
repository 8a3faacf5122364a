// Subcommand registration for the `v2v` binary: each Add*Command attaches its subcommands
// and their options to the app and sets the callback that runs it. Callbacks report
// failure by throwing CommandError (caught in main and turned into a message and exit 1).
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <stdexcept>
#include <string>

#include "core/status.h"
#include "sim/dataset.h"
#include "vehicle/experiment_config.h"

namespace v2v::runtime {
class VehicleNode;
}

namespace v2v::cli {

struct CommandError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws CommandError with the status message unless OK.
inline void Check(const Status& s) {
  if (!s.ok()) throw CommandError(s.message());
}

// Options every subcommand shares.
struct GlobalOptions {
  std::string config_path;  // empty: built-in defaults (== deploy/configs/default.json)
};

// The config named by --config (or the defaults): its sim section and the BEV grid its
// "perception" section selects (vehicle/experiment_config.h), checked before any work.
vehicle::ExperimentConfig LoadConfigOrThrow(const GlobalOptions& g);

// From now on SIGINT and SIGTERM set the returned flag and stop the node set with
// SetNodeToStop (if any) — long commands end cleanly, writing what they have.
const std::atomic<bool>* StopOnSignals();
void SetNodeToStop(runtime::VehicleNode* node);  // nullptr: none

// --split, parsed into `split` (whose value is the default).
void AddSplitOption(CLI::App* cmd, sim::Split& split);

// This binary (nodes and probe peers are more processes of it); throws when unknown.
std::string SelfBinary();
// Throws unless the weights at `path` (resolved as core/model_paths.h does) exist; "" passes.
void NeedWeights(const std::string& path);

// Each in its own file: sim, node + fleet (runtime_commands.cc), stress, score, replay, train,
// eval, bench (bench_command.cc; its transport/security and codec subcommands, with inspect
// and plot, in bench_transport.cc and codec_commands.cc).
void AddSimCommand(CLI::App& app, const GlobalOptions& g);
void AddRuntimeCommands(CLI::App& app, const GlobalOptions& g);
void AddStressCommand(CLI::App& app, const GlobalOptions& g);
void AddScoreCommand(CLI::App& app);
void AddReplayCommand(CLI::App& app);
void AddTrainCommand(CLI::App& app, const GlobalOptions& g);
void AddEvalCommand(CLI::App& app, const GlobalOptions& g);
void AddBenchCommand(CLI::App& app, const GlobalOptions& g);
void AddBenchTransportCommands(CLI::App* bench);
void AddCodecCommands(CLI::App& app, CLI::App* bench, const GlobalOptions& g);

}  // namespace v2v::cli
