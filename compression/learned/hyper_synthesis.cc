#include "compression/learned/hyper_synthesis.h"

#include <algorithm>
#include <cmath>

#include "compression/learned/scale_table.h"

namespace v2v::compression {
namespace {

// Same-padded 3x3 convolution, stride 1. Per output element the sum runs over input
// channel, then kernel row, then kernel column, always in that order; the innermost loop
// runs across output columns (vectorisable without changing any element's order).
void Conv3x3(const Conv3x3Weights& cw, const std::vector<float>& in, int h, int w, std::vector<float>* out) {
  const size_t plane = static_cast<size_t>(h) * w;
  out->assign(static_cast<size_t>(cw.out) * plane, 0.0f);
  for (int co = 0; co < cw.out; ++co) {
    float* o = out->data() + co * plane;
    std::fill(o, o + plane, cw.bias[co]);
    for (int ci = 0; ci < cw.in; ++ci) {
      const float* src = in.data() + ci * plane;
      const float* k = cw.weight.data() + (static_cast<size_t>(co) * cw.in + ci) * 9;
      for (int ky = 0; ky < 3; ++ky)
        for (int kx = 0; kx < 3; ++kx) {
          const float kv = k[ky * 3 + kx];
          const int x0 = std::max(0, 1 - kx), x1 = std::min(w, w + 1 - kx);
          for (int y = std::max(0, 1 - ky); y < std::min(h, h + 1 - ky); ++y) {
            const float* s = src + static_cast<size_t>(y + ky - 1) * w;
            float* d = o + static_cast<size_t>(y) * w;
            for (int x = x0; x < x1; ++x) d[x] += kv * s[x + kx - 1];
          }
        }
    }
  }
}

Status ConvOk(const Conv3x3Weights& c, const char* name) {
  if (c.in <= 0 || c.out <= 0 || c.weight.size() != static_cast<size_t>(c.in) * c.out * 9 ||
      c.bias.size() != static_cast<size_t>(c.out))
    return InvalidArgumentError(std::string("hyper-synthesis weights ") + name + " have the wrong size");
  for (float v : c.weight)
    if (!std::isfinite(v)) return InvalidArgumentError(std::string("hyper-synthesis weights ") + name + " are not finite");
  return Status::Ok();
}

}  // namespace

Status HyperSynthesisWeights::Validate(int w_channels, int y_channels) const {
  V2V_RETURN_IF_ERROR(ConvOk(hs1, "hs1"));
  V2V_RETURN_IF_ERROR(ConvOk(hs2, "hs2"));
  if (hs1.in != w_channels || hs1.out != 4 * hs2.in || hs2.out != y_channels)
    return InvalidArgumentError("hyper-synthesis weights do not match the codec's channels");
  return Status::Ok();
}

int32_t ScaleIndexOf(float log_sigma, double min_scale, double max_scale, int levels) {
  if (!std::isfinite(log_sigma)) return levels - 1;
  const double a = std::log(min_scale), b = std::log(max_scale);
  const double t = (static_cast<double>(log_sigma) - a) / ((b - a) / (levels - 1));
  if (t <= 0) return 0;
  if (t >= levels - 1) return levels - 1;
  return static_cast<int32_t>(std::ceil(t));
}

std::vector<float> HyperSynthesisLogScale(const HyperSynthesisWeights& wt, const std::vector<int32_t>& w_hat, int h, int w) {
  std::vector<float> in(w_hat.begin(), w_hat.end());
  std::vector<float> a;
  Conv3x3(wt.hs1, in, h, w, &a);
  // PixelShuffle(2): channel c*4 + dy*2 + dx of the low-res map becomes (c, 2y+dy, 2x+dx); ReLU.
  const int hidden = wt.hs2.in, H = 2 * h, W = 2 * w;
  std::vector<float> up(static_cast<size_t>(hidden) * H * W);
  for (int c = 0; c < hidden; ++c)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const float* src = a.data() + static_cast<size_t>(c * 4 + dy * 2 + dx) * h * w;
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x)
            up[(static_cast<size_t>(c) * H + 2 * y + dy) * W + 2 * x + dx] = std::max(0.0f, src[y * w + x]);
      }
  std::vector<float> log_sigma;
  Conv3x3(wt.hs2, up, H, W, &log_sigma);
  return log_sigma;
}

std::vector<int32_t> ScaleIndexes(const HyperSynthesisWeights& wt, const std::vector<int32_t>& w_hat, int w_channels, int h,
                                  int w) {
  (void)w_channels;
  const std::vector<float> log_sigma = HyperSynthesisLogScale(wt, w_hat, h, w);
  std::vector<int32_t> idx(log_sigma.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = ScaleIndexOf(log_sigma[i], kScaleMin, kScaleMax, kScaleLevels);
  return idx;
}

}  // namespace v2v::compression
