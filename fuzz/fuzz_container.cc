// Container parser and the torch-free feature decoders (raw, quant8+zstd). The first input
// byte picks whether checksums are resealed, so both the CRC rejections and the decoders
// behind them are explored.
#include <cstring>

#include "compression/bitstream_container.h"
#include "compression/feature_codec.h"
#include "fuzz/fuzz_target.h"
#include "fuzz/reseal.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace v2v::compression;
  if (size == 0) return 0;
  std::vector<uint8_t> b(data + 1, data + size);
  if (data[0] & 1) v2v::fuzz::ResealContainer(b);
  ContainerError e;
  auto view = ParseContainer(b.data(), b.size(), &e);
  if (view.ok()) (void)DescribeContainer(*view, b.size());
  static const auto raw = MakeRawCodec();
  static const auto qz = MakeQuantZstdCodec();
  auto a = raw->Decode(b.data(), b.size());
  auto q = qz->Decode(b.data(), b.size());
  if (a.ok() && static_cast<int64_t>(a->data.size()) != a->Elements()) __builtin_trap();
  if (q.ok() && static_cast<int64_t>(q->data.size()) != q->Elements()) __builtin_trap();
  return 0;
}
