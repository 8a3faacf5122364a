// The other process of LearnedCodecDeterminism.CrossProcessDecodeIsBitIdentical (a helper,
// not a test): decodes a message with 2 torch threads and writes z_hat's float32 bytes.
// Usage: learned_codec_decode_child MODEL.pt MESSAGE.bin OUT.bin [bf16]
#include <torch/torch.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <iterator>
#include <vector>

#include "compression/learned/learned_codec.h"

int main(int argc, char** argv) {
  const bool bf16 = argc == 5 && std::string(argv[4]) == "bf16";
  if (argc != 4 && !bf16) {
    std::fprintf(stderr, "usage: %s MODEL.pt MESSAGE.bin OUT.bin [bf16]\n", argv[0]);
    return 2;
  }
  at::set_num_threads(2);
  auto codec = v2v::compression::LoadLearnedCodec(argv[1]);
  if (!codec.ok()) {
    std::fprintf(stderr, "%s\n", codec.status().message().c_str());
    return 1;
  }
  if (bf16) (*codec)->SetSynthesisPrecision(v2v::Precision::kBFloat16);
  std::ifstream in(argv[2], std::ios::binary);
  const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  auto z = (*codec)->Decode(bytes.data(), bytes.size());
  if (!z.ok()) {
    std::fprintf(stderr, "%s\n", z.status().message().c_str());
    return 1;
  }
  std::ofstream out(argv[3], std::ios::binary);
  out.write(reinterpret_cast<const char*>(z->data.data()), static_cast<std::streamsize>(z->data.size() * sizeof(float)));
  return out ? 0 : 1;
}
