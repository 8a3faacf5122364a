// A synthetic BEV feature map for the learned-codec suites (learned_codec_test.cc,
// checkerboard_context_test.cc): square blobs of activity on a zero background, as a
// backbone's ReLU z looks (objects and road), each blob lit in about a third of the channels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "compression/feature_codec.h"

namespace v2v::compression {

struct BlobShape {
  int side = 3;              // cells per blob edge
  float lo = 0.0f, hi = 3.0f;  // activation range
  bool flat = false;         // one value per blob and channel (spatially smooth) or one per cell
};

// 40 blobs placed by `seed`; the same seed and shape give the same map.
inline FeatureMap BlobFeatureMap(uint64_t seed, int c, int h, int w, const BlobShape& s = {}) {
  FeatureMap m{c, h, w, std::vector<float>(static_cast<size_t>(c) * h * w, 0.0f)};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(s.lo, s.hi);
  for (int b = 0; b < 40; ++b) {
    const int y0 = static_cast<int>(rng() % h), x0 = static_cast<int>(rng() % w);
    for (int ch = 0; ch < c; ++ch) {
      if (rng() % 3 != 0) continue;
      const float blob_value = s.flat ? u(rng) : 0.0f;
      for (int dy = 0; dy < s.side; ++dy)
        for (int dx = 0; dx < s.side; ++dx)
          if (y0 + dy < h && x0 + dx < w) m.data[(static_cast<size_t>(ch) * h + y0 + dy) * w + x0 + dx] = s.flat ? blob_value : u(rng);
    }
  }
  return m;
}

}  // namespace v2v::compression
