// Comma-separated non-negative integers as command lines and spec files give them
// ("30000,300000", "4,17,3"): every token whole digits, each at most `max`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace v2v {

// Empty tokens ("4,,17") are skipped when `skip_empty`, an error otherwise. InvalidArgument
// names the first bad token.
StatusOr<std::vector<uint64_t>> ParseUnsignedList(const std::string& text, uint64_t max, bool skip_empty);

}  // namespace v2v
