// v2v: one binary, git-style subcommands. `v2v --help` lists them.
#include <malloc.h>
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>

#include "cli/commands.h"
#include "core/executable_path.h"
#include "core/model_paths.h"
#include "runtime/node/vehicle_node.h"

namespace {
std::atomic<bool> g_stop_requested{false};
std::atomic<v2v::runtime::VehicleNode*> g_node_to_stop{nullptr};
extern "C" void OnStopSignal(int) {
  g_stop_requested.store(true);
  if (v2v::runtime::VehicleNode* n = g_node_to_stop.load()) n->Stop();  // an atomic store: signal-safe
}
}  // namespace

const std::atomic<bool>* v2v::cli::StopOnSignals() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return &g_stop_requested;
}

void v2v::cli::SetNodeToStop(runtime::VehicleNode* node) {
  g_node_to_stop.store(node);
  if (node != nullptr && g_stop_requested.load()) node->Stop();  // a signal before the node existed
}

std::string v2v::cli::SelfBinary() {
  const std::string self = v2v::ExecutablePath();
  if (self.empty()) throw CommandError("cannot find the v2v binary (/proc/self/exe)");
  return self;
}

void v2v::cli::NeedWeights(const std::string& path) {
  if (!path.empty() && ::access(v2v::ResolveModelPath(path).c_str(), R_OK) != 0) throw CommandError("weights not found: " + path);
}

int main(int argc, char** argv) {
  // Frames of 0.3-3 MB are allocated and freed every sweep. glibc serves such sizes with
  // fresh mmaps, and page faults are slow on this class of VM (measured: they dominated
  // ray casting and transport latency); keep large blocks on the heap and never trim it.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{"v2v — V2VNet cooperative perception over DDS: simulator, training, evaluation, vehicle nodes and fleets"};
  app.set_version_flag("--version", "v2v 0.1.0");
  app.require_subcommand(1);
  app.fallthrough();  // --config may also follow the subcommand
  v2v::cli::GlobalOptions global;
  app.add_option("--config", global.config_path, "experiment config (JSON); default: built-in = deploy/configs/default.json")
      ->check(CLI::ExistingFile);
  // Through the environment, so that the node processes a fleet starts find them too.
  app.add_option_function<std::string>(
         "--models-dir", [](const std::string& d) { ::setenv(v2v::kModelsDirEnv, d.c_str(), 1); },
         "where the shipped weights are (deploy/models/<model>/... paths resolve here first; also $V2V_MODELS_DIR); "
         "default: the working directory's deploy/models, the install prefix's share/v2v/models, the source tree's")
      ->check(CLI::ExistingDirectory);
  v2v::cli::AddSimCommand(app, global);
  v2v::cli::AddRuntimeCommands(app, global);
  v2v::cli::AddStressCommand(app, global);
  v2v::cli::AddScoreCommand(app);
  v2v::cli::AddReplayCommand(app);
  v2v::cli::AddTrainCommand(app, global);
  v2v::cli::AddEvalCommand(app, global);
  v2v::cli::AddBenchCommand(app, global);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const v2v::cli::CommandError& e) {
    std::fprintf(stderr, "v2v: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
