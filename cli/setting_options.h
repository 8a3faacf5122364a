// Command-line flags made from node settings (vehicle/node_settings.h): each setting with a
// flag becomes an option bound to its field, with its help, its default shown (unless it has
// a "not set" value) and its valid values checked as the spec file's reader checks them.
#pragma once

#include <vector>

#include "cli/commands.h"
#include "vehicle/node_settings.h"

namespace v2v::cli {

void AddSettingOptions(CLI::App* cmd, const std::vector<vehicle::NodeSetting>& settings);

}  // namespace v2v::cli
