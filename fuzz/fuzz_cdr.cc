// The CDR decoder of the v2v messages (runtime/transport/cdr.h) on arbitrary bytes, as
// `v2v replay` meets them in a recording: the first byte picks the kind. Every outcome is an
// error or a message that encodes again and decodes to the same bytes.
#include "fuzz/fuzz_target.h"
#include "runtime/transport/cdr.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const auto kind = static_cast<v2v::runtime::TopicKind>(data[0] % 4);
  auto m = v2v::runtime::DecodeCdr(kind, data + 1, size - 1);
  if (!m.ok()) return 0;
  auto again = v2v::runtime::EncodeCdr(*m);
  if (!again.ok()) __builtin_trap();
  auto back = v2v::runtime::DecodeCdr(kind, again->data(), again->size());
  if (!back.ok()) __builtin_trap();
  auto twice = v2v::runtime::EncodeCdr(*back);
  if (!twice.ok() || *twice != *again) __builtin_trap();
  return 0;
}
