#include "perception/sparse_conv.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace v2v::perception {

size_t SparseConv3x3(const SparseConvShape& s, const float* in, const float* weight, float* out, float* scratch) {
  const int ho = s.OutHeight(), wo = s.OutWidth(), oc = s.out_channels;
  // Weights as [c][kh][kw][o] so one input voxel adds a contiguous run of oc values.
  std::vector<float> wt(static_cast<size_t>(s.in_channels) * 9 * oc);
  for (int o = 0; o < oc; ++o)
    for (int c = 0; c < s.in_channels; ++c)
      for (int k = 0; k < 9; ++k) wt[(static_cast<size_t>(c) * 9 + k) * oc + o] = weight[(static_cast<size_t>(o) * s.in_channels + c) * 9 + k];
  std::fill(scratch, scratch + static_cast<size_t>(ho) * wo * oc, 0.0f);
  size_t nonzero = 0;
  for (int c = 0; c < s.in_channels; ++c) {
    const float* plane = in + static_cast<size_t>(c) * s.height * s.width;
    for (int y = 0; y < s.height; ++y) {
      const float* row = plane + static_cast<size_t>(y) * s.width;
      for (int x = 0; x < s.width; ++x) {
        // Skip runs of 8 zero words at once: the scan over the mostly empty input is
        // what this layer's time is spent on.
        if ((x & 7) == 0 && x + 8 <= s.width) {
          uint32_t bits[8];
          std::memcpy(bits, row + x, sizeof(bits));
          uint32_t any = 0;
          for (int i = 0; i < 8; ++i) any |= bits[i];
          if (any == 0) {
            x += 7;
            continue;
          }
        }
        const float v = row[x];
        if (v == 0.0f) continue;
        ++nonzero;
        // Output (oy, ox) reads input (oy * stride - padding + kh, ox * stride - padding + kw).
        for (int kh = 0; kh < 3; ++kh) {
          const int ty = y + s.padding - kh;
          if (ty < 0 || ty % s.stride != 0 || ty / s.stride >= ho) continue;
          for (int kw = 0; kw < 3; ++kw) {
            const int tx = x + s.padding - kw;
            if (tx < 0 || tx % s.stride != 0 || tx / s.stride >= wo) continue;
            float* acc = scratch + (static_cast<size_t>(ty / s.stride) * wo + tx / s.stride) * oc;
            const float* w = wt.data() + (static_cast<size_t>(c) * 9 + kh * 3 + kw) * oc;
            for (int o = 0; o < oc; ++o) acc[o] += v * w[o];
          }
        }
      }
    }
  }
  for (int o = 0; o < oc; ++o) {
    float* plane = out + static_cast<size_t>(o) * ho * wo;
    for (int i = 0; i < ho * wo; ++i) plane[i] = scratch[static_cast<size_t>(i) * oc + o];
  }
  return nonzero;
}

}  // namespace v2v::perception
