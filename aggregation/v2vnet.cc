#include "aggregation/v2vnet.h"

#include <algorithm>
#include <cmath>

#include "aggregation/bev_warp.h"
#include "tensor/onednn_conv.h"

namespace v2v::aggregation {
namespace {

namespace nn = torch::nn;

nn::Conv2d Conv1x1(int in, int out, bool bias = true) { return nn::Conv2d(nn::Conv2dOptions(in, out, 1).bias(bias)); }
nn::Conv2d Depthwise3x3(int channels) {
  return nn::Conv2d(nn::Conv2dOptions(channels, channels, 3).padding(1).groups(channels));
}
// The convs hold the parameters (plain Conv2d files); forward runs them through oneDNN
// (tensor/onednn_conv.h: faster here and thread-count independent). The depthwise
// 3 x 3 too: oneDNN's grouped conv is ~6x faster forward and ~20x forward + backward than
// nine shifted multiply-adds at 64 x 100 x 40 (measured on one thread, batch 1 and 4).
torch::Tensor Conv(const nn::Conv2dImpl& c, const torch::Tensor& x) { return tensor::OneDnnConv(c, x); }

// Rows [r0, r0 + rows) x columns [c0, c0 + cols) of a map.
struct Box {
  int64_t r0 = 0, rows = 0, c0 = 0, cols = 0;
  torch::Tensor Of(const torch::Tensor& x) const { return x.narrow(2, r0, rows).narrow(3, c0, cols); }
  // The same cells of a sampling grid (N x rows x cols x 2).
  torch::Tensor OfGrid(const torch::Tensor& g) const { return g.narrow(1, r0, rows).narrow(2, c0, cols); }
};

// Crops are rounded up to a multiple of this many cells along each axis (shifted to stay on
// the map). oneDNN builds a primitive for every new input shape, and in a fleet every sweep's
// poses give every sender's crop a new shape: that cost ~6 ms a sweep (`v2v bench vehicle
// --reps 1`, every sweep on a new frame, fp32: aggregate 30.5 ms p50 unrounded, 25.3 with 8,
// 23.4 with 16, 25.0 with 32). Rounded, the shapes repeat and its primitive cache serves
// them. Exact: a bigger crop only adds cells the overlap mask zeroes, or sender cells that
// nothing samples.
constexpr int64_t kCropQuantum = 16;

// [lo, lo + n) grown to a multiple of kCropQuantum inside [0, size): {start, length}.
std::pair<int64_t, int64_t> RoundedSpan(int64_t lo, int64_t n, int64_t size) {
  const int64_t len = std::min(size, (n + kCropQuantum - 1) / kCropQuantum * kCropQuantum);
  return {std::clamp<int64_t>(lo, 0, size - len), len};
}
Box Rounded(const Box& b, int64_t rows, int64_t cols) {
  const auto [r0, nr] = RoundedSpan(b.r0, b.rows, rows);
  const auto [c0, nc] = RoundedSpan(b.c0, b.cols, cols);
  return {r0, nr, c0, nc};
}

// The mask's bounding box grown by `halo` cells, clipped to the map and rounded (the whole
// map if !crop). A scan of the mask's values on the CPU (a handful of tensor ops and host
// syncs before).
Box OverlapBox(const torch::Tensor& mask, int64_t halo, bool crop) {
  const int64_t h = mask.size(2), w = mask.size(3);
  if (!crop) return {0, h, 0, w};
  const torch::Tensor m = mask.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  const float* p = m.data_ptr<float>();
  int64_t r_lo = h, r_hi = -1, c_lo = w, c_hi = -1;
  for (int64_t n = 0; n < m.size(0) * m.size(1); ++n)
    for (int64_t r = 0; r < h; ++r)
      for (int64_t c = 0; c < w; ++c)
        if (p[(n * h + r) * w + c] > 0) {
          r_lo = std::min(r_lo, r), r_hi = std::max(r_hi, r);
          c_lo = std::min(c_lo, c), c_hi = std::max(c_hi, c);
        }
  if (r_hi < 0) return {0, h, 0, w};
  const int64_t r0 = std::max<int64_t>(0, r_lo - halo), r1 = std::min(h, r_hi + 1 + halo);
  const int64_t c0 = std::max<int64_t>(0, c_lo - halo), c1 = std::min(w, c_hi + 1 + halo);
  return Rounded({r0, r1 - r0, c0, c1 - c0}, h, w);
}

// The star topology's crops for one sender: the receiver's overlap box (+ the message
// depthwise's halo), the sender cells its sample points read (their bilinear neighbours along
// each axis, from one pass over them) and those + the delay compensation's 1-cell halo,
// rounded: the only sender cells the receiver's result depends on. The whole map if !crop.
struct StarCrops {
  Box overlap, read, with_halo;
};
StarCrops StarCropsFor(const WarpSampling& ws, bool crop) {
  const int64_t rows = ws.mask.size(2), cols = ws.mask.size(3);
  StarCrops k;
  k.overlap = OverlapBox(ws.mask, 1, crop);
  k.read = k.with_halo = {0, rows, 0, cols};
  if (!crop) return k;
  const torch::Tensor gc =
      k.overlap.OfGrid(ws.grid).detach().to(torch::kCPU, torch::kFloat32).contiguous();
  const float* uv = gc.data_ptr<float>();
  float u_min = uv[0], u_max = uv[0], v_min = uv[1], v_max = uv[1];
  for (int64_t i = 1; i < gc.numel() / 2; ++i) {
    u_min = std::min(u_min, uv[2 * i]), u_max = std::max(u_max, uv[2 * i]);
    v_min = std::min(v_min, uv[2 * i + 1]), v_max = std::max(v_max, uv[2 * i + 1]);
  }
  auto span = [](float lo_coord, float hi_coord, int64_t size) {
    // In float, as grid_sample's un-normalisation (and the tensor ops this replaced) compute it.
    auto index = [size](float coord) { return ((coord + 1.0f) * static_cast<float>(size) - 1.0f) / 2.0f; };
    const int64_t lo = std::clamp<int64_t>(static_cast<int64_t>(std::floor(index(lo_coord))), 0, size - 1);
    const int64_t hi = std::clamp<int64_t>(static_cast<int64_t>(std::floor(index(hi_coord))) + 1, 0, size - 1);
    return std::pair<int64_t, int64_t>{lo, hi};
  };
  const auto [r_lo, r_hi] = span(v_min, v_max, rows);
  const auto [c_lo, c_hi] = span(u_min, u_max, cols);
  k.read = {r_lo, r_hi - r_lo + 1, c_lo, c_hi - c_lo + 1};
  const int64_t r0 = std::max<int64_t>(0, r_lo - 1), c0 = std::max<int64_t>(0, c_lo - 1);
  k.with_halo = Rounded({r0, std::min(rows - 1, r_hi + 1) - r0 + 1, c0, std::min(cols - 1, c_hi + 1) - c0 + 1}, rows, cols);
  return k;
}

void ZeroInit(nn::Conv2d& c) {
  torch::NoGradGuard ng;
  c->weight.zero_();
  if (c->bias.defined()) c->bias.zero_();
}

}  // namespace

const char* SenderRejectionName(SenderRejection r) {
  switch (r) {
    case SenderRejection::kBadShape: return "bad_shape";
    case SenderRejection::kNonFinitePose: return "non_finite_pose";
    case SenderRejection::kBadDelay: return "bad_delay";
    case SenderRejection::kNoOverlap: return "no_overlap";
    case SenderRejection::kCount: break;
  }
  return "unknown";
}

DelayCompensationImpl::DelayCompensationImpl(int channels) {
  // (Module names avoid Python keywords: the archive format is TorchScript.)
  mix_in = register_module("mix_in", Conv1x1(channels + 1, channels));
  depthwise = register_module("depthwise", Depthwise3x3(channels));
  mix_out = register_module("mix_out", Conv1x1(channels, channels));
  ZeroInit(mix_out);
}

torch::Tensor DelayCompensationImpl::forward(const torch::Tensor& z, double dt_s) {
  torch::Tensor x;
  if (!is_training() && !torch::GradMode::is_enabled()) {
    // Inference: the Δt plane is constant, so its column of mix_in (a 1 x 1 conv, no
    // padding) is a bias — no plane to fill and no concatenation to copy, seven times a sweep.
    const int64_t c = z.size(1);
    const torch::Tensor bias = mix_in->bias + mix_in->weight.narrow(1, c, 1).flatten() * (dt_s / 0.1);
    x = tensor::OneDnnConv1x1(z, mix_in->weight.narrow(1, 0, c), bias).relu_();
  } else {
    const torch::Tensor plane = torch::full({z.size(0), 1, z.size(2), z.size(3)}, dt_s / 0.1, z.options());
    x = Conv(*mix_in, torch::cat({z, plane}, 1)).relu_();
  }
  return z + Conv(*mix_out, Conv(*depthwise, x).relu_());
}

MessageNetImpl::MessageNetImpl(int state, int channels, bool sender_geometry) {
  from_sender = register_module("from_sender", Conv1x1(state, channels));
  from_receiver = register_module("from_receiver", Conv1x1(state, channels, false));
  from_heading = register_module("from_heading", nn::Linear(nn::LinearOptions(2, channels).bias(false)));
  depthwise = register_module("depthwise", Depthwise3x3(channels));
  out = register_module("out", Conv1x1(channels, channels));
  if (sender_geometry) {
    steer_cos = register_parameter("steer_cos", torch::zeros({channels, state, 1, 1}));
    steer_sin = register_parameter("steer_sin", torch::zeros({channels, state, 1, 1}));
    from_offset = register_module("from_offset", Conv1x1(2, channels, false));
    ZeroInit(from_offset);
  }
}

torch::Tensor MessageNetImpl::ReceiverTerm(const torch::Tensor& h_j) { return Conv(*from_receiver, h_j); }

torch::Tensor MessageNetImpl::SenderTerm(const torch::Tensor& warped_h_i, double relative_heading,
                                         const torch::Tensor& subcell_offset) {
  const double c = std::cos(relative_heading), s = std::sin(relative_heading);
  const torch::Tensor cs = torch::tensor({static_cast<float>(c), static_cast<float>(s)}, warped_h_i.options());
  const torch::Tensor bias = from_heading->forward(cs).view({1, -1, 1, 1});
  // An input narrower than the state is its leading channels (the rest zeros): narrow the
  // weights instead of widening the input.
  const bool narrow = warped_h_i.size(1) < from_sender->weight.size(1);
  if (!from_offset && !narrow) return Conv(*from_sender, warped_h_i) + bias;
  torch::Tensor w = from_offset ? from_sender->weight + c * steer_cos + s * steer_sin : from_sender->weight;
  if (narrow) w = w.narrow(1, 0, warped_h_i.size(1));
  torch::Tensor term = tensor::OneDnnConv1x1(warped_h_i, w, from_sender->bias) + bias;
  if (from_offset) term = term + Conv(*from_offset, subcell_offset);
  return term;
}

torch::Tensor MessageNetImpl::Hidden(const torch::Tensor& sender_term, const torch::Tensor& receiver_term) {
  // ReLUs in place on fresh results (a conv's backward needs its input, not its output).
  return Conv(*depthwise, (sender_term + receiver_term).relu_()).relu_();
}

torch::Tensor MessageNetImpl::SumOfMessages(const torch::Tensor& masked_hidden_sum, const torch::Tensor& coverage) {
  // sum_i mask_i (W a_i + b) = W (sum_i mask_i a_i) + b coverage: `out` is per cell and linear.
  return tensor::OneDnnConv1x1(masked_hidden_sum, out->weight, torch::Tensor()) + out->bias.view({1, -1, 1, 1}) * coverage;
}

torch::Tensor MessageNetImpl::forward(const torch::Tensor& sender_term, const torch::Tensor& receiver_term) {
  return Conv(*out, Hidden(sender_term, receiver_term));
}

ConvGruImpl::ConvGruImpl(int input, int hidden) {
  gates = register_module("gates", Conv1x1(input + hidden, 2 * hidden));
  cand_x = register_module("cand_x", Conv1x1(input, hidden));
  cand_h = register_module("cand_h", Conv1x1(hidden, hidden, false));
}

torch::Tensor ConvGruImpl::forward(const torch::Tensor& x, const torch::Tensor& h) {
  if (!is_training() && !torch::GradMode::is_enabled()) {
    // Inference: the same arithmetic in place, on the conv outputs (nothing is kept for a
    // backward pass): half the elementwise passes' fresh 1.3 MB buffers at z size.
    const torch::Tensor g = Conv(*gates, torch::cat({x, h}, 1)).sigmoid_();
    const int64_t c = h.size(1);
    torch::Tensor cand = Conv(*cand_x, x).addcmul_(g.narrow(1, c, c), Conv(*cand_h, h));
    cand.mul_(2).sigmoid_().mul_(2).sub_(1);  // tanh, as below
    return cand.sub_(h).mul_(g.narrow(1, 0, c)).add_(h);
  }
  const std::vector<torch::Tensor> g = torch::sigmoid(Conv(*gates, torch::cat({x, h}, 1))).chunk(2, 1);
  const torch::Tensor& update = g[0];
  const torch::Tensor& reset = g[1];
  // tanh(a) as 2 sigmoid(2a) - 1: the same function, ~2x faster here (this libtorch's tanh
  // is Sleef's AVX2 u10 kernel, ~0.7 ms on 80 x 100 x 40; its sigmoid ~0.15 ms).
  const torch::Tensor cand = torch::sigmoid(2 * (Conv(*cand_x, x) + reset * Conv(*cand_h, h))) * 2 - 1;
  return h + update * (cand - h);
}

V2VNetImpl::V2VNetImpl(const V2VNetConfig& c, const perception::BevGrid& g) : config(c), grid(g) {
  delay = register_module("delay", DelayCompensation(c.z_channels));
  message = register_module("message", MessageNet(c.State(), c.message_channels, c.sender_geometry));
  gru = register_module("gru", ConvGru(c.message_channels, c.State()));
  auto last = Conv1x1(c.z_channels, c.z_channels);
  ZeroInit(last);
  output_mlp = register_module("output_mlp", nn::Sequential(Conv1x1(c.State(), c.z_channels), nn::ReLU(), last));

}

std::optional<SenderCells> V2VNetImpl::SenderCellsRead(const Se2& T_k_i, std::shared_ptr<const WarpSampling>* sampling) const {
  if (config.full_graph || !crop_to_overlap) return std::nullopt;
  if (!std::isfinite(T_k_i.x()) || !std::isfinite(T_k_i.y()) || !std::isfinite(T_k_i.heading())) return std::nullopt;
  auto shared = std::make_shared<const WarpSampling>(SamplingFor(T_k_i, grid, torch::TensorOptions().dtype(torch::kFloat32)));
  const WarpSampling& ws = *shared;
  if (sampling) *sampling = shared;
  if (ws.mask.sum().item<double>() == 0.0) return std::nullopt;
  const Box b = StarCropsFor(ws, true).with_halo;
  return SenderCells{b.r0, b.rows, b.c0, b.cols};
}

torch::Tensor V2VNetImpl::forward(const torch::Tensor& z_self, const std::vector<SenderInput>& senders,
                                  AggregationStats* stats) {
  AggregationStats local;
  AggregationStats& st = stats ? *stats : local;
  auto widen = [&](const torch::Tensor& z) {
    if (config.state_extra == 0) return z;
    return torch::cat({z, torch::zeros({z.size(0), config.state_extra, z.size(2), z.size(3)}, z.options())}, 1);
  };
  struct Node {
    torch::Tensor h;  // full graph only
    Se2 T_k_n;
  };
  // The senders' messages to one node: sender terms, masks and boxes cropped alike
  // (OverlapBox), the mask-aware mean over the senders covering each cell (as MaskedMean:
  // the same sums in the same order), then the GRU update.
  struct Incoming {
    std::vector<torch::Tensor> terms, masks;  // cropped to boxes[i]
    std::vector<Box> boxes;
    torch::Tensor coverage;                   // full map: senders covering each cell
    void Add(torch::Tensor term, const torch::Tensor& full_mask, const Box& b) {
      terms.push_back(std::move(term));
      masks.push_back(b.Of(full_mask));
      boxes.push_back(b);
      coverage = coverage.defined() ? coverage + full_mask : full_mask;
    }
  };
  auto incoming = [&](const std::vector<Warped>& warped, const std::vector<double>& headings) {
    Incoming in;
    for (size_t i = 0; i < warped.size(); ++i) {
      const Box b = OverlapBox(warped[i].mask, 1, crop_to_overlap);
      in.Add(message->SenderTerm(b.Of(warped[i].features), headings[i], b.Of(warped[i].subcell_offset)), warped[i].mask, b);
    }
    return in;
  };
  // Star: a sender's message term on the receiver's overlap box. The sender's state is its
  // delay-compensated z (the widened state's extra channels are zeros, so they are left
  // out); with crop_to_overlap the compensation runs only on the sender cells the box's
  // sample points read (StarCropsFor; SenderCellsRead tells a receiver which they are) —
  // exact, since its only spatial op is a 3 x 3.
  auto star_term = [&](const SenderInput& s, const WarpSampling& ws, Incoming& in) {
    const StarCrops k = StarCropsFor(ws, crop_to_overlap);
    const Box& b = k.overlap;
    const torch::Tensor g = b.OfGrid(ws.grid);
    torch::Tensor h0;
    if (crop_to_overlap) {
      const torch::Tensor d = delay->forward(k.with_halo.Of(s.z), s.dt_s);
      h0 = torch::zeros_like(s.z);
      k.read.Of(h0).copy_(d.narrow(2, k.read.r0 - k.with_halo.r0, k.read.rows).narrow(3, k.read.c0 - k.with_halo.c0, k.read.cols));
    } else {
      h0 = delay->forward(s.z, s.dt_s);
    }
    const torch::Tensor features = SampleAt(h0, g) * b.Of(ws.mask);
    in.Add(message->SenderTerm(features, s.T_k_i.heading(), b.Of(ws.subcell_offset)), ws.mask, b);
  };

  std::vector<Node> nodes{{widen(delay->forward(z_self, 0.0)), Se2()}};
  Incoming star;  // star topology: every sender's message to the receiver
  for (const SenderInput& s : senders) {
    auto reject = [&](SenderRejection r) { ++st.rejected[static_cast<int>(r)]; };
    if (!s.z.defined() || s.z.sizes() != z_self.sizes() || s.z.scalar_type() != z_self.scalar_type()) {
      reject(SenderRejection::kBadShape);
      continue;
    }
    if (!std::isfinite(s.T_k_i.x()) || !std::isfinite(s.T_k_i.y()) || !std::isfinite(s.T_k_i.heading())) {
      reject(SenderRejection::kNonFinitePose);
      continue;
    }
    if (!std::isfinite(s.dt_s) || std::abs(s.dt_s) > kMaxDelayS) {
      reject(SenderRejection::kBadDelay);
      continue;
    }
    const WarpSampling ws = s.sampling && s.z.scalar_type() == torch::kFloat32 ? *s.sampling : SamplingFor(s.T_k_i, grid, s.z.options());
    if (ws.mask.sum().item<double>() == 0.0) {
      reject(SenderRejection::kNoOverlap);
      continue;
    }
    ++st.fused;
    if (config.full_graph) {
      nodes.push_back({widen(delay->forward(s.z, s.dt_s)), s.T_k_i});
    } else {
      star_term(s, ws, star);
    }
  }

  auto aggregate = [&](const torch::Tensor& h_j, const Incoming& in) {
    if (in.terms.empty()) return gru->forward(torch::zeros({h_j.size(0), config.message_channels, h_j.size(2), h_j.size(3)}, h_j.options()), h_j);
    const torch::Tensor r = message->ReceiverTerm(h_j);
    // The messages' last conv runs once on their masked sum (MessageNet::SumOfMessages), not
    // once per sender.
    torch::Tensor sum = torch::zeros({h_j.size(0), config.message_channels, h_j.size(2), h_j.size(3)}, h_j.options());
    for (size_t i = 0; i < in.terms.size(); ++i) {
      const Box& b = in.boxes[i];
      b.Of(sum).add_(message->Hidden(in.terms[i], b.Of(r)) * in.masks[i]);  // in place on the box's view (autograd records it)
    }
    return gru->forward(message->SumOfMessages(sum, in.coverage) / torch::clamp_min(in.coverage, 1.0), h_j);
  };

  torch::Tensor h_k;
  if (!config.full_graph) {
    h_k = nodes[0].h;
    for (int l = 0; l < config.rounds; ++l) h_k = aggregate(h_k, star);
  } else {
    std::vector<torch::Tensor> h;
    for (const Node& n : nodes) h.push_back(n.h);
    for (int l = 0; l < config.rounds; ++l) {
      std::vector<torch::Tensor> next(h.size());
      for (size_t j = 0; j < nodes.size(); ++j) {
        std::vector<Warped> warped;
        std::vector<double> headings;
        const Se2 T_j_k = nodes[j].T_k_n.inverse();
        for (size_t i = 0; i < nodes.size(); ++i) {
          if (i == j) continue;
          const Se2 T_j_i = T_j_k * nodes[i].T_k_n;
          warped.push_back(WarpToReceiver(h[i], T_j_i, grid));
          headings.push_back(T_j_i.heading());
        }
        next[j] = aggregate(h[j], incoming(warped, headings));
      }
      h = std::move(next);
    }
    h_k = h[0];
  }
  const nn::Conv2dImpl& mlp_in = *output_mlp->ptr(0)->as<nn::Conv2dImpl>();
  const nn::Conv2dImpl& mlp_out = *output_mlp->ptr(2)->as<nn::Conv2dImpl>();
  return z_self + Conv(mlp_out, Conv(mlp_in, h_k).relu_());
}

}  // namespace v2v::aggregation
