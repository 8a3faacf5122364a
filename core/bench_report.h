// What every `v2v bench` measurement hands the CLI: the JSON its docs/bench/ file holds
// (without "host", which the caller adds from core/host_cpu.h) and the markdown it prints.
#pragma once

#include <string>

namespace v2v {

struct BenchReport {
  std::string json;
  std::string table;
};

}  // namespace v2v
