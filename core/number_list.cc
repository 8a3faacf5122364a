#include "core/number_list.h"

#include <cctype>

namespace v2v {

StatusOr<std::vector<uint64_t>> ParseUnsignedList(const std::string& text, uint64_t max, bool skip_empty) {
  std::vector<uint64_t> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    const std::string tok = text.substr(start, comma - start);
    start = comma + 1;
    if (tok.empty()) {
      if (skip_empty) continue;
      return InvalidArgumentError("empty number in '" + text + "'");
    }
    uint64_t v = 0;
    for (char c : tok) {
      if (!std::isdigit(static_cast<unsigned char>(c))) return InvalidArgumentError("not a non-negative integer: '" + tok + "'");
      if (v > (max - static_cast<uint64_t>(c - '0')) / 10) return InvalidArgumentError("'" + tok + "' exceeds " + std::to_string(max));
      v = v * 10 + static_cast<uint64_t>(c - '0');
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace v2v
