// The fusion half of `v2v eval` (methods output, lidar, v2vnet, v2vnet+codec and the paper's
// studies): options registered on the eval subcommand, run when a fusion method or a study
// is chosen.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aggregation/train/fusion_eval.h"
#include "cli/commands.h"

namespace v2v::cli {

struct FusionEvalCli {
  aggregation::FusionEvalOptions options;
  std::string methods;  // comma-separated
  std::string study;    // empty: one evaluation of `methods`
  std::string out_dir = "docs/studies";
  perception::BevGrid grid;  // from the config (LoadGridOrThrow)
  std::string dump_dir;      // non-empty: gt.json + METHOD_det.json in the scoring format
};
std::shared_ptr<FusionEvalCli> AddFusionEvalOptions(CLI::App* eval);
// --dump-scoring: DIR/gt.json (from the first method's frames; every method scores the same
// ground truth) and DIR/METHOD_det.json per method, in v2v score's format.
void DumpScoringFiles(const std::string& dir,
                      const std::vector<std::pair<std::string, const std::vector<perception::EvalFrame>*>>& methods);
// method: the --method value (a fusion method or "all"); split/snippets/stride/threads from the shared options.
void RunFusionEval(const sim::SimConfig& config, FusionEvalCli& f, const std::string& method, const std::string& out_json,
                   const std::string& plot);

}  // namespace v2v::cli
