// An experiment config file (deploy/configs/*.json) as every command and node reads it: its
// "sim" section (sim/sim_config.h) and the BEV grid its "perception" section selects
// (perception/grid_config.h), checked against each other, so a bad config is refused before
// any work starts. An empty path is the built-in defaults (== deploy/configs/default.json).
#pragma once

#include <string>

#include "core/status.h"
#include "perception/bev_grid.h"
#include "sim/sim_config.h"

namespace v2v::vehicle {

struct ExperimentConfig {
  sim::SimConfig sim;
  perception::BevGrid grid;
};

// Errors name the file: a missing or malformed file, a bad section, or a grid that stacks
// more past sweeps than the dataset's first frame has.
StatusOr<ExperimentConfig> LoadExperimentConfig(const std::string& path);
// The resolved config as one JSON file (`v2v sim config`): its sim section and its grid as a
// perception section; loading it gives the same config.
std::string ExperimentConfigToJson(const ExperimentConfig& c);

}  // namespace v2v::vehicle
