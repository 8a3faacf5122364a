// A 3 x 3 convolution (no bias) computed from the non-zero inputs only, for the backbone's
// first layer: a BEV occupancy tensor is ~2 % non-zero, so scattering each occupied voxel
// into the outputs it reaches costs ~2 % of the dense convolution's multiply-adds. Why by
// hand: no Debian package offers a CPU sparse convolution (spconv, MinkowskiEngine and
// torchsparse are CUDA/Python projects). Torch-free; single-threaded, so its result does
// not depend on the thread count. Used at inference only (training keeps torch's conv).
#pragma once

#include <cstddef>

namespace v2v::perception {

struct SparseConvShape {
  int in_channels = 0, height = 0, width = 0;  // input C x H x W
  int out_channels = 0;
  int stride = 1, padding = 1;
  int OutHeight() const { return (height + 2 * padding - 3) / stride + 1; }
  int OutWidth() const { return (width + 2 * padding - 3) / stride + 1; }
};

// out (out_channels x OutHeight x OutWidth, row-major) = conv2d(in, weight) where weight is
// out_channels x in_channels x 3 x 3 (torch's layout). Returns the number of non-zero
// inputs. `scratch` must hold OutHeight * OutWidth * out_channels floats (the
// channel-last accumulator; contents on entry are ignored).
size_t SparseConv3x3(const SparseConvShape& s, const float* in, const float* weight, float* out, float* scratch);

}  // namespace v2v::perception
