// Runs a fuzz target without libFuzzer: every file of the corpus directories given on the
// command line, then `--mutations N` random mutations of them (byte flips, truncation,
// insertion, splicing; fixed seed). A crash or sanitizer report fails the ctest.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "fuzz/fuzz_target.h"

int main(int argc, char** argv) {
  std::vector<std::vector<uint8_t>> corpus;
  long mutations = 2000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--mutations") == 0 && i + 1 < argc) {
      mutations = std::atol(argv[++i]);
      continue;
    }
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(argv[i], ec)) {
      std::ifstream f(e.path(), std::ios::binary);
      corpus.emplace_back(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
  }
  if (corpus.empty()) corpus.push_back({});
  for (const auto& c : corpus) LLVMFuzzerTestOneInput(c.data(), c.size());
  std::mt19937_64 rng(12345);
  for (long k = 0; k < mutations; ++k) {
    std::vector<uint8_t> b = corpus[rng() % corpus.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      switch (rng() % 5) {
        case 0:
          if (!b.empty()) b[rng() % b.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
          break;
        case 1:
          if (!b.empty()) b[rng() % b.size()] = static_cast<uint8_t>(rng());
          break;
        case 2:
          if (!b.empty()) b.resize(rng() % b.size());
          break;
        case 3:
          b.insert(b.begin() + static_cast<long>(b.empty() ? 0 : rng() % b.size()), static_cast<uint8_t>(rng()));
          break;
        case 4: {
          const auto& o = corpus[rng() % corpus.size()];
          if (!o.empty() && !b.empty()) {
            const size_t at = rng() % b.size(), from = rng() % o.size();
            const size_t n = std::min(b.size() - at, o.size() - from);
            std::memcpy(b.data() + at, o.data() + from, n);
          }
          break;
        }
      }
    }
    LLVMFuzzerTestOneInput(b.data(), b.size());
  }
  std::printf("ran %zu corpus inputs and %ld mutations\n", corpus.size(), mutations);
  return 0;
}
