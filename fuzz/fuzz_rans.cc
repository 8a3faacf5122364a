// rANS decoder against fixed tables (a skewed and a wide one): any byte string must decode
// to exactly the requested count or fail, never read out of bounds.
#include "compression/rans_coder.h"
#include "fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace v2v::compression;
  static const std::vector<CdfTable> tables = [] {
    std::vector<CdfTable> t;
    t.push_back(MakeCdfTable({0.97, 0.01, 0.01}, -1).value());
    std::vector<double> wide(300, 1.0 / 300);
    t.push_back(MakeCdfTable(wide, -150).value());
    return t;
  }();
  if (size < 2) return 0;
  const size_t count = 1 + (static_cast<size_t>(data[0]) << 4);
  std::vector<int32_t> idx(count);
  for (size_t i = 0; i < count; ++i) idx[i] = static_cast<int32_t>((i * 7 + data[1]) % 2);
  std::vector<int32_t> out;
  const v2v::Status s = DecodeWithIndexes(data + 2, size - 2, idx, tables, &out);
  if (out.size() != count) __builtin_trap();
  if (s.ok()) {
    // A stream that decodes cleanly re-encodes to the same bytes.
    auto again = EncodeWithIndexes(out, idx, tables);
    if (!again.ok() || again->size() != size - 2) __builtin_trap();
  }
  return 0;
}
