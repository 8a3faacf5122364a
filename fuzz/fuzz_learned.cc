// The learned codec's decoder end to end (container, both rANS streams, the deterministic
// hyper-synthesis on arbitrary hyper-latents, g_s) with the shipped model. Checksums are
// resealed so mutations get past the CRC. Model: $V2V_CODEC_MODEL or the shipped one.
#include <cmath>
#include <cstdlib>
#include <memory>

#include "compression/learned/learned_codec.h"
#include "fuzz/fuzz_target.h"
#include "fuzz/reseal.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace v2v::compression;
  static const std::unique_ptr<LearnedCodec> codec = [] {
    const char* env = std::getenv("V2V_CODEC_MODEL");
    auto c = LoadLearnedCodec(env ? env : V2V_SOURCE_DIR "/deploy/models/codec/model.pt");
    if (!c.ok()) {
      std::fprintf(stderr, "fuzz_learned: %s\n", c.status().ToString().c_str());
      std::abort();
    }
    SetTorchThreads(1);
    return std::move(*c);
  }();
  std::vector<uint8_t> b(data, data + size);
  v2v::fuzz::ResealContainer(b);
  auto r = codec->Decode(b.data(), b.size());
  if (r.ok()) {
    if (r->Elements() != static_cast<int64_t>(r->data.size())) __builtin_trap();
    for (float v : r->data)
      if (!std::isfinite(v)) __builtin_trap();
  }
  return 0;
}
