// How a `v2v bench` subcommand is declared (its settings as flags, --out) and how every bench
// ends: the report's table on stdout, its JSON with the host it ran on (core/host_cpu.h: the
// same code runs 2x apart on hosts of the same size, so no number goes out without it)
// written to OUT.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/setting_options.h"
#include "core/bench_report.h"
#include "core/host_cpu.h"
#include "core/host_cpu_json.h"

namespace v2v::cli {

// Prints the table, adds "host" to the JSON and writes it to `out` (nothing when empty).
// Throws CommandError when the file cannot be written.
void EmitBenchReport(const BenchReport& r, const std::string& out, const HostCpu& host = DescribeHostCpu(), int indent = 1);
void EmitBenchReport(nlohmann::json j, const std::string& table, const std::string& out, const HostCpu& host = DescribeHostCpu(),
                     int indent = 1);

// Throws CommandError, before a bench spends minutes, when `out` (non-empty) cannot be
// written: its directory is missing (the defaults, docs/bench/..., are relative to the
// repository root) or it names a directory.
void CheckBenchOut(const std::string& out);

// A bench's subcommand: its settings as flags, --out (default `out`) and `run(out)`.
template <typename Options, typename Run>
void AddBenchSubcommand(CLI::App* bench, const char* name, const char* help, std::vector<Setting> (*settings)(Options&), const char* out,
              Run run) {
  auto* cmd = bench->add_subcommand(name, help);
  auto o = std::make_shared<Options>();
  auto path = std::make_shared<std::string>(out);
  AddSettingOptions(cmd, settings(*o));
  cmd->add_option("--out", *path, "JSON report (empty: none)")->capture_default_str();
  cmd->callback([o, path, run] {
    CheckBenchOut(*path);
    run(*o, *path);
  });
}

}  // namespace v2v::cli
