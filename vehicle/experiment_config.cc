#include "vehicle/experiment_config.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "perception/grid_config.h"

namespace v2v::vehicle {

StatusOr<ExperimentConfig> LoadExperimentConfig(const std::string& path) {
  ExperimentConfig e;
  if (path.empty()) return e;
  V2V_ASSIGN_OR_RETURN(e.sim, sim::LoadSimConfig(path));
  V2V_ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  auto grid = perception::BevGridFromConfigText(text);
  if (!grid.ok()) return Status(grid.status().code(), path + ": " + grid.status().message());
  // A sample stacks the past sweeps of its frame: the first dataset frame must have them.
  if (grid->past_sweeps - 1 > e.sim.dataset.first_frame)
    return InvalidArgumentError(path + ": perception.grid.past_sweeps needs sim.dataset.first_frame >= past_sweeps - 1");
  e.grid = *grid;
  return e;
}

std::string ExperimentConfigToJson(const ExperimentConfig& c) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(sim::SimConfigToJsonText(c.sim));
  j["perception"] = nlohmann::ordered_json::parse(perception::BevGridToConfigJson(c.grid));
  return j.dump(2);
}

}  // namespace v2v::vehicle
