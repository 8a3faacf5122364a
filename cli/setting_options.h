// Command-line flags made from settings (core/setting.h): each setting with a flag becomes an
// option bound to its field, with its help, its default shown (unless it has a "not set"
// value or is a flag or a list) and its valid values checked as a spec file's reader checks
// them. A list of strings is a repeatable option.
#pragma once

#include <vector>

#include "cli/commands.h"
#include "core/setting.h"

namespace v2v::cli {

void AddSettingOptions(CLI::App* cmd, const std::vector<Setting>& settings);

// With --spec FILE every setting comes from the file: throws when `cmd` got any other flag,
// or a --config other than the spec's `spec_config`.
void RequireOnlySpec(CLI::App* cmd, const GlobalOptions& g, const std::string& spec_file, const std::string& spec_config);

}  // namespace v2v::cli
