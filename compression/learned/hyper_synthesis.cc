#include "compression/learned/hyper_synthesis.h"

#include <algorithm>
#include <cmath>

#include "compression/learned/scale_table.h"

namespace v2v::compression {
namespace {

// Same-padded 3x3 convolution, stride 1. Per output element the sum starts at the bias and
// runs over input channel, then kernel row, then kernel column, always in that order. The
// input is zero-padded so that every element takes all nine taps (a tap on the border adds
// +-0, which leaves every value but the sign of a zero unchanged), and the output is
// computed on the padded row stride: one long loop per input channel over the whole plane,
// with the nine taps in registers, vectorised across elements without changing any
// element's order.
//
// Built once per ISA and picked at load time (GCC function multiversioning): wider vectors
// compute more elements per instruction, each with the same IEEE multiplies and adds in the
// same order (no FMA: -ffp-contract=off), so every clone gives the same bits — a sender on an
// AVX-512 host and a receiver on an SSE2-only one agree.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void Conv3x3(const Conv3x3Weights& cw, const std::vector<float>& in, int h, int w, std::vector<float>* out) {
  const int P = w + 2;  // padded row stride
  const size_t plane = static_cast<size_t>(h) * w, padded = static_cast<size_t>(h + 2) * P;
  std::vector<float> pad(static_cast<size_t>(cw.in) * padded, 0.0f);
  for (int ci = 0; ci < cw.in; ++ci)
    for (int y = 0; y < h; ++y)
      std::copy_n(in.data() + ci * plane + static_cast<size_t>(y) * w, w, pad.data() + ci * padded + static_cast<size_t>(y + 1) * P + 1);
  // Output (y, x) sits at y * P + x; the last valid one is (h - 1) * P + w - 1, whose farthest
  // tap is the padded plane's last element.
  const size_t n = static_cast<size_t>(h - 1) * P + w;
  out->assign(static_cast<size_t>(cw.out) * plane, 0.0f);
  // Four output channels at a time share each input load; every one still sums bias, then
  // input channel by input channel, each channel's nine taps in order.
  constexpr int kBlock = 4;
  std::vector<float> acc(kBlock * n);
  for (int co0 = 0; co0 < cw.out; co0 += kBlock) {
    const int nb = std::min(kBlock, cw.out - co0);
    for (int b = 0; b < nb; ++b) std::fill_n(acc.data() + b * n, n, cw.bias[co0 + b]);
    for (int ci = 0; ci < cw.in; ++ci) {
      const float* s = pad.data() + ci * padded;
      const float* __restrict r0 = s;
      const float* __restrict r1 = s + P;
      const float* __restrict r2 = s + 2 * P;
      if (nb == kBlock) {
        const float* k = cw.weight.data() + (static_cast<size_t>(co0) * cw.in + ci) * 9;
        const size_t step = static_cast<size_t>(cw.in) * 9;  // to the next output channel's taps
        float kk[kBlock][9];
        for (int b = 0; b < kBlock; ++b) std::copy_n(k + b * step, 9, kk[b]);
        float* __restrict a0 = acc.data();
        float* __restrict a1 = acc.data() + n;
        float* __restrict a2 = acc.data() + 2 * n;
        float* __restrict a3 = acc.data() + 3 * n;
        for (size_t i = 0; i < n; ++i) {
          const float x0 = r0[i], x1 = r0[i + 1], x2 = r0[i + 2], x3 = r1[i], x4 = r1[i + 1], x5 = r1[i + 2], x6 = r2[i],
                      x7 = r2[i + 1], x8 = r2[i + 2];
          float* const as[kBlock] = {a0, a1, a2, a3};
          for (int b = 0; b < kBlock; ++b) {
            float v = as[b][i];
            v += kk[b][0] * x0;
            v += kk[b][1] * x1;
            v += kk[b][2] * x2;
            v += kk[b][3] * x3;
            v += kk[b][4] * x4;
            v += kk[b][5] * x5;
            v += kk[b][6] * x6;
            v += kk[b][7] * x7;
            v += kk[b][8] * x8;
            as[b][i] = v;
          }
        }
        continue;
      }
      for (int b = 0; b < nb; ++b) {
        const float* k = cw.weight.data() + (static_cast<size_t>(co0 + b) * cw.in + ci) * 9;
        const float k0 = k[0], k1 = k[1], k2 = k[2], k3 = k[3], k4 = k[4], k5 = k[5], k6 = k[6], k7 = k[7], k8 = k[8];
        float* __restrict a = acc.data() + b * n;
        for (size_t i = 0; i < n; ++i) {
          float v = a[i];
          v += k0 * r0[i];
          v += k1 * r0[i + 1];
          v += k2 * r0[i + 2];
          v += k3 * r1[i];
          v += k4 * r1[i + 1];
          v += k5 * r1[i + 2];
          v += k6 * r2[i];
          v += k7 * r2[i + 1];
          v += k8 * r2[i + 2];
          a[i] = v;
        }
      }
    }
    for (int b = 0; b < nb; ++b) {
      float* o = out->data() + static_cast<size_t>(co0 + b) * plane;
      for (int y = 0; y < h; ++y) std::copy_n(acc.data() + b * n + static_cast<size_t>(y) * P, w, o + static_cast<size_t>(y) * w);
    }
  }
}

Status ConvOk(const Conv3x3Weights& c, const char* name) {
  if (c.in <= 0 || c.out <= 0 || c.weight.size() != static_cast<size_t>(c.in) * c.out * 9 ||
      c.bias.size() != static_cast<size_t>(c.out))
    return InvalidArgumentError(std::string("codec weights ") + name + " have the wrong size");
  for (float v : c.weight)
    if (!std::isfinite(v)) return InvalidArgumentError(std::string("codec weights ") + name + " are not finite");
  for (float v : c.bias)
    if (!std::isfinite(v)) return InvalidArgumentError(std::string("codec weights ") + name + " are not finite");
  return Status::Ok();
}

}  // namespace

Status ValidateConv3x3(const Conv3x3Weights& c, int in, int out, const char* name) {
  V2V_RETURN_IF_ERROR(ConvOk(c, name));
  if (c.in != in || c.out != out)
    return InvalidArgumentError(std::string("codec weights ") + name + " do not match the codec's channels");
  return Status::Ok();
}

std::vector<float> DeterministicConv3x3(const Conv3x3Weights& c, const std::vector<float>& in, int h, int w) {
  std::vector<float> out;
  Conv3x3(c, in, h, w, &out);
  return out;
}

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
