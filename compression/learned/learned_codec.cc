#include "compression/learned/learned_codec.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "compression/learned/hyper_synthesis.h"
#include "compression/learned/hyperprior_net.h"
#include "compression/rans_coder.h"
#include "core/model_paths.h"

namespace v2v::compression {
namespace {

StatusOr<std::vector<CdfTable>> ReadTables(torch::serialize::InputArchive& in, const std::string& name) {
  torch::Tensor flat, len, off;
  in.read(name + "_cdf", flat);
  in.read(name + "_len", len);
  in.read(name + "_off", off);
  if (flat.dim() != 1 || len.dim() != 1 || off.dim() != 1 || len.size(0) != off.size(0) || len.size(0) == 0)
    return DataLossError("codec tables " + name + " are malformed");
  flat = flat.to(torch::kInt64).contiguous();
  len = len.to(torch::kInt64).contiguous();
  off = off.to(torch::kInt64).contiguous();
  std::vector<CdfTable> tables;
  int64_t p = 0;
  for (int64_t i = 0; i < len.size(0); ++i) {
    const int64_t n = len[i].item<int64_t>();
    if (n < 2 || p + n > flat.size(0)) return DataLossError("codec tables " + name + " are truncated");
    CdfTable t;
    const int64_t o = off[i].item<int64_t>();
    // Latents are clamped to +-kMaxLatentMagnitude; a table beyond that range would let an
    // escape exceed the size bound a receiver checks (RansMaxStreamBytes).
    if (o < -kMaxLatentMagnitude || o + len[i].item<int64_t>() > kMaxLatentMagnitude)
      return DataLossError("codec table offset out of range");
    t.offset = static_cast<int32_t>(o);
    for (int64_t k = 0; k < n; ++k) {
      const int64_t v = flat[p + k].item<int64_t>();
      if (v < 0 || v > kRansTotal) return DataLossError("codec table value out of range");
      t.cdf.push_back(static_cast<uint32_t>(v));
    }
    p += n;
    V2V_RETURN_IF_ERROR(t.Validate());
    tables.push_back(std::move(t));
  }
  if (p != flat.size(0)) return DataLossError("codec tables " + name + " have trailing values");
  return tables;
}

Conv3x3Weights ConvWeightsOf(const torch::nn::Conv2d& conv) {
  Conv3x3Weights w;
  const torch::Tensor k = conv->weight.detach().to(torch::kFloat32).contiguous();
  const torch::Tensor b = conv->bias.detach().to(torch::kFloat32).contiguous();
  w.out = static_cast<int>(k.size(0));
  w.in = static_cast<int>(k.size(1));
  w.weight.assign(k.data_ptr<float>(), k.data_ptr<float>() + k.numel());
  w.bias.assign(b.data_ptr<float>(), b.data_ptr<float>() + b.numel());
  return w;
}

std::vector<int32_t> RoundToInts(const torch::Tensor& t) {
  const torch::Tensor r = torch::clamp(torch::round(t), -kMaxLatentMagnitude, kMaxLatentMagnitude).to(torch::kInt32).contiguous();
  return std::vector<int32_t>(r.data_ptr<int32_t>(), r.data_ptr<int32_t>() + r.numel());
}

// The sparse form's cell mask: symbols 0 (not sent), 1 (sent) and the escape, frequencies from
// the kept count in integer arithmetic so encoder and decoder build the same table.
CdfTable MaskTable(size_t kept, size_t cells) {
  const uint64_t spare = kRansTotal - 1;  // the escape keeps one count
  uint64_t f1 = (static_cast<uint64_t>(kept) * spare + cells / 2) / std::max<size_t>(cells, 1);
  f1 = std::clamp<uint64_t>(f1, 1, spare - 1);
  CdfTable t;
  t.cdf = {0, static_cast<uint32_t>(spare - f1), static_cast<uint32_t>(spare), kRansTotal};
  return t;
}

void Put16(std::vector<uint8_t>& b, size_t v) {
  b.push_back(static_cast<uint8_t>(v & 0xff));
  b.push_back(static_cast<uint8_t>(v >> 8));
}
size_t Get16(const uint8_t* p) { return static_cast<size_t>(p[0]) | (static_cast<size_t>(p[1]) << 8); }

// y's element i (channel-major, raster within a channel) is on an anchor cell.
bool AnchorElement(size_t i, Shape3 ys) {
  const size_t cell = i % (static_cast<size_t>(ys.h) * ys.w);
  return IsAnchorCell(static_cast<int64_t>(cell / ys.w), static_cast<int64_t>(cell % ys.w));
}

class HyperpriorCodec final : public LearnedCodec {
 public:
  HyperpriorCodec(HyperpriorNet net, std::vector<CdfTable> w_tables, std::vector<CdfTable> y_tables, HyperSynthesisWeights hs,
                  Conv3x3Weights context)
      : net_(std::move(net)),
        w_tables_(std::move(w_tables)),
        y_tables_(std::move(y_tables)),
        hs_(std::move(hs)),
        cx_(std::move(context)),
        context_(net_->config.context != 0) {
    net_->eval();
  }

  CodecId id() const override { return budget_ > 0 ? CodecId::kLearnedSparse : CodecId::kLearnedHyperprior; }
  void SetSynthesisPrecision(Precision p) override { net_->synthesis_precision = p; }
  void SetByteBudget(size_t bytes) override { budget_ = std::min(bytes, kMaxLearnedByteBudget); }
  size_t byte_budget() const override { return budget_; }
  LearnedCodecShape shape() const override {
    return {net_->config.z_channels, net_->config.y_channels, net_->config.w_channels, context_};
  }

  StatusOr<std::vector<uint8_t>> Encode(const FeatureMap& m) const override {
    V2V_ASSIGN_OR_RETURN(Latents l, Analyse(m));
    V2V_ASSIGN_OR_RETURN(std::vector<uint8_t> w_bytes, EncodeWithIndexes(l.w, l.w_index, w_tables_));
    if (budget_ > 0) return EncodeSparse(m.Shape(), l, std::move(w_bytes), nullptr);
    V2V_ASSIGN_OR_RETURN(std::vector<std::vector<uint8_t>> y_streams, YStreams(l, nullptr));
    std::vector<std::vector<uint8_t>> sections = {std::move(w_bytes)};
    for (auto& y : y_streams) sections.push_back(std::move(y));
    V2V_ASSIGN_OR_RETURN(std::vector<uint8_t> out, WriteContainer(id(), m.Shape(), {l.y_shape, l.w_shape}, sections));
    if (out.size() > MaxBytes(m.Shape())) return InternalError("learned codec: message above its own size bound");
    return out;
  }

  StatusOr<std::vector<uint8_t>> EncodeRanked(const FeatureMap& m, const std::vector<float>& cell_priority) const override {
    if (budget_ == 0) return InvalidArgumentError("learned codec: ranked cells need a byte budget (the sparse form)");
    const Shape3 ys = YShape(m.Shape());
    if (cell_priority.size() != static_cast<size_t>(ys.h) * ys.w)
      return InvalidArgumentError("learned codec: " + std::to_string(cell_priority.size()) + " cell priorities for " +
                                  std::to_string(static_cast<size_t>(ys.h) * ys.w) + " latent cells");
    for (float p : cell_priority)
      if (!std::isfinite(p)) return InvalidArgumentError("learned codec: a cell priority is not finite");
    V2V_ASSIGN_OR_RETURN(Latents l, Analyse(m));
    V2V_ASSIGN_OR_RETURN(std::vector<uint8_t> w_bytes, EncodeWithIndexes(l.w, l.w_index, w_tables_));
    return EncodeSparse(m.Shape(), l, std::move(w_bytes), &cell_priority);
  }

  // The hyper-latent's and the latent's rANS streams at their longest (RansMaxStreamBytes;
  // with the context, y's anchor and other streams apart), and the sparse form's mask; 0 for
  // a shape this codec cannot code. The bound of either form, so a receiver admits both
  // whatever its own budget.
  size_t MaxBytes(Shape3 z) const override {
    if (!CheckZShape(z.c, z.h, z.w).ok()) return 0;
    const Shape3 ys = YShape(z);
    size_t y_bound = RansMaxStreamBytes(static_cast<size_t>(ys.Elements()));
    if (context_) {
      const size_t anchors = AnchorElements(ys);
      y_bound = RansMaxStreamBytes(anchors) + RansMaxStreamBytes(static_cast<size_t>(ys.Elements()) - anchors);
    }
    return kContainerHeaderBytes + RansMaxStreamBytes(static_cast<size_t>(WShape(z).Elements())) + y_bound + kMaskHeaderBytes +
           RansMaxStreamBytes(static_cast<size_t>(ys.h) * ys.w);
  }

  StatusOr<double> IdealBits(const FeatureMap& m) const override {
    V2V_ASSIGN_OR_RETURN(Latents l, Analyse(m));
    double bits = 0;
    for (size_t i = 0; i < l.w.size(); ++i) bits += compression::IdealBits(l.w[i], w_tables_[l.w_index[i]]);
    const CodedY k = CodeY(l, nullptr);
    for (size_t i = 0; i < k.values.size(); ++i) bits += compression::IdealBits(k.values[i], y_tables_[k.indexes[i]]);
    return bits;
  }

  StatusOr<FeatureMap> Decode(const uint8_t* data, size_t size) const override { return DecodeCells(data, size, nullptr); }
  StatusOr<FeatureMap> DecodeWindow(const uint8_t* data, size_t size, const CellWindow& window) const override {
    return DecodeCells(data, size, &window);
  }

 private:
  struct Latents {
    std::vector<int32_t> w, w_index, y, y_index;
    std::vector<float> y_real, y_log_sigma;  // y before rounding and h_s's log sigma: the context's inputs
    Shape3 y_shape, w_shape;
  };
  // How each element of y is coded: the symbol, its scale index and (with the context) the
  // mean the receiver adds back.
  struct CodedY {
    std::vector<int32_t> values, indexes;
    std::vector<float> mean;
  };

  static size_t AnchorElements(Shape3 ys) {
    size_t n = 0;
    for (size_t i = 0; i < static_cast<size_t>(ys.Elements()); ++i) n += AnchorElement(i, ys) ? 1 : 0;
    return n;
  }

  // The context's prediction for every element from the anchors' decoded values (zero off
  // the anchors and on anchor cells not sent): mean 0 and h_s's index on the anchors, c_x's
  // mean and offset index elsewhere. Deterministic (hyper_synthesis.h), so both sides agree.
  void Predict(const std::vector<float>& log_sigma, const std::vector<float>& anchor_hat, Shape3 ys, std::vector<float>* mean,
               std::vector<int32_t>* index) const {
    const std::vector<float> out = DeterministicConv3x3(cx_, anchor_hat, ys.h, ys.w);
    const size_t n = static_cast<size_t>(ys.Elements());
    mean->assign(n, 0.0f);
    index->resize(n);
    for (size_t i = 0; i < n; ++i) {
      if (AnchorElement(i, ys)) {
        (*index)[i] = ScaleIndexOf(log_sigma[i], kScaleMin, kScaleMax, kScaleLevels);
        continue;
      }
      (*mean)[i] = out[i];
      (*index)[i] = ScaleIndexOf(log_sigma[i] + out[n + i], kScaleMin, kScaleMax, kScaleLevels);  // channel C + c: the offset
    }
  }

  // Without the context: round(y) under h_s's indexes. With it: the anchors so, every other
  // element round(y - mean) under its offset index, the context seeing only the anchors sent
  // (`keep`, one flag per cell; null: all).
  CodedY CodeY(const Latents& l, const std::vector<uint8_t>* keep) const {
    CodedY k;
    if (!context_) {
      k.values = l.y;
      k.indexes = l.y_index;
      return k;
    }
    const Shape3 ys = l.y_shape;
    const size_t cells = static_cast<size_t>(ys.h) * ys.w;
    std::vector<float> anchor_hat(l.y.size(), 0.0f);
    for (size_t i = 0; i < l.y.size(); ++i)
      if (AnchorElement(i, ys) && (!keep || (*keep)[i % cells])) anchor_hat[i] = static_cast<float>(l.y[i]);
    Predict(l.y_log_sigma, anchor_hat, ys, &k.mean, &k.indexes);
    k.values.resize(l.y.size());
    for (size_t i = 0; i < l.y.size(); ++i)
      k.values[i] = AnchorElement(i, ys) ? l.y[i]
                                         : static_cast<int32_t>(std::clamp<float>(std::round(l.y_real[i] - k.mean[i]),
                                                                                  -kMaxLatentMagnitude, kMaxLatentMagnitude));
    return k;
  }

  // y's rANS streams of the cells `keep` flags (null: all): one, or with the context the
  // anchors' then the rest's.
  StatusOr<std::vector<std::vector<uint8_t>>> YStreams(const Latents& l, const std::vector<uint8_t>* keep) const {
    const CodedY k = CodeY(l, keep);
    const size_t cells = static_cast<size_t>(l.y_shape.h) * l.y_shape.w;
    const int parts = context_ ? 2 : 1;
    std::vector<std::vector<uint8_t>> streams;
    for (int part = 0; part < parts; ++part) {
      std::vector<int32_t> values, indexes;
      for (size_t i = 0; i < k.values.size(); ++i) {
        if (keep && !(*keep)[i % cells]) continue;
        if (context_ && AnchorElement(i, l.y_shape) != (part == 0)) continue;
        values.push_back(k.values[i]);
        indexes.push_back(k.indexes[i]);
      }
      V2V_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, EncodeWithIndexes(values, indexes, y_tables_));
      streams.push_back(std::move(bytes));
    }
    return streams;
  }

  // The whole map (window null) or, synthesised, only the window's cells (the rest zero). The
  // entropy decoding is the same either way: every symbol is read.
  StatusOr<FeatureMap> DecodeCells(const uint8_t* data, size_t size, const CellWindow* window) const {
    V2V_ASSIGN_OR_RETURN(const ContainerView c, ParseContainer(data, size));
    const bool sparse = c.header.codec == CodecId::kLearnedSparse;
    if (!sparse && c.header.codec != CodecId::kLearnedHyperprior) return InvalidArgumentError("not a learned-codec bitstream");
    const Shape3 z = c.header.tensor;
    V2V_RETURN_IF_ERROR(CheckZShape(z.c, z.h, z.w));
    const CellWindow all{0, z.h, 0, z.w};
    const CellWindow& win = window ? *window : all;
    V2V_RETURN_IF_ERROR(CheckWindow(win, z.h, z.w));
    const Shape3 ys = YShape(z), ws = WShape(z);
    // A model with the context writes y in two streams: a message from a model without it
    // (or the other way round) has the wrong number of sections and is refused here.
    const size_t y_sections = context_ ? 2 : 1;
    if (c.header.latents.size() != 2 || !(c.header.latents[0] == ys) || !(c.header.latents[1] == ws) ||
        c.sections.size() != 1 + (sparse ? 1 : 0) + y_sections)
      return DataLossError("learned bitstream's latent shapes or sections do not match this model");
    std::vector<int32_t> w_hat;
    V2V_RETURN_IF_ERROR(DecodeWithIndexes(c.sections[0], c.header.section_lengths[0], ChannelIndexes(ws), w_tables_, &w_hat));
    V2V_RETURN_IF_ERROR(CheckMagnitudes(w_hat));
    const size_t cells = static_cast<size_t>(ys.h) * ys.w;
    std::vector<uint8_t> keep;
    if (sparse) {
      V2V_ASSIGN_OR_RETURN(keep, ReadMask(c.sections[1], c.header.section_lengths[1], cells));
    }
    const size_t first_y = sparse ? 2 : 1;
    auto sent = [&](size_t i) { return !sparse || keep[i % cells] != 0; };
    std::vector<float> y_hat(static_cast<size_t>(ys.Elements()), 0.0f);
    if (!context_) {
      const std::vector<int32_t> y_index = ScaleIndexes(hs_, w_hat, ws.c, ws.h, ws.w);
      V2V_RETURN_IF_ERROR(DecodeInto(c, first_y, y_index, [&](size_t i) { return sent(i); }, nullptr, &y_hat));
    } else {
      const std::vector<float> log_sigma = HyperSynthesisLogScale(hs_, w_hat, ws.h, ws.w);
      std::vector<int32_t> anchor_index(y_hat.size());
      for (size_t i = 0; i < y_hat.size(); ++i) anchor_index[i] = ScaleIndexOf(log_sigma[i], kScaleMin, kScaleMax, kScaleLevels);
      V2V_RETURN_IF_ERROR(
          DecodeInto(c, first_y, anchor_index, [&](size_t i) { return sent(i) && AnchorElement(i, ys); }, nullptr, &y_hat));
      std::vector<float> mean;
      std::vector<int32_t> index;
      Predict(log_sigma, y_hat, ys, &mean, &index);
      V2V_RETURN_IF_ERROR(
          DecodeInto(c, first_y + 1, index, [&](size_t i) { return sent(i) && !AnchorElement(i, ys); }, &mean, &y_hat));
      // A cell not sent decodes as the prior's mode: the context's mean off the anchors.
      for (size_t i = 0; i < y_hat.size(); ++i)
        if (!sent(i) && !AnchorElement(i, ys)) y_hat[i] = mean[i];
    }
    torch::NoGradGuard g;
    const torch::Tensor y = torch::from_blob(y_hat.data(), {1, ys.c, ys.h, ys.w}, torch::kFloat32);
    FeatureMap out{z.c, z.h, z.w, {}};
    if (!window) {
      const torch::Tensor zh = net_->Synthesis(y).contiguous();
      out.data.assign(zh.data_ptr<float>(), zh.data_ptr<float>() + zh.numel());
    } else {
      out.data.assign(static_cast<size_t>(out.Elements()), 0.0f);
      const torch::Tensor zh = net_->SynthesisWindow(y, win.row0, win.rows, win.col0, win.cols);
      torch::from_blob(out.data.data(), {1, z.c, z.h, z.w}).narrow(2, win.row0, win.rows).narrow(3, win.col0, win.cols).copy_(zh);
    }
    for (float v : out.data)
      if (!std::isfinite(v)) return DataLossError("learned bitstream decodes to non-finite features");
    return out;
  }

  // Section `s`'s symbols, one for each element `take` selects in order, each with its index;
  // the element's decoded value is the symbol plus `mean` (null: 0).
  template <typename Take>
  Status DecodeInto(const ContainerView& c, size_t s, const std::vector<int32_t>& index, Take take, const std::vector<float>* mean,
                    std::vector<float>* y_hat) const {
    std::vector<int32_t> indexes;
    for (size_t i = 0; i < y_hat->size(); ++i)
      if (take(i)) indexes.push_back(index[i]);
    std::vector<int32_t> values;
    V2V_RETURN_IF_ERROR(DecodeWithIndexes(c.sections[s], c.header.section_lengths[s], indexes, y_tables_, &values));
    V2V_RETURN_IF_ERROR(CheckMagnitudes(values));
    size_t next = 0;
    for (size_t i = 0; i < y_hat->size(); ++i)
      if (take(i)) (*y_hat)[i] = static_cast<float>(values[next++]) + (mean ? (*mean)[i] : 0.0f);
    return Status::Ok();
  }

  // The sparse form (header comment). Cells go in order of `priority` when given (highest
  // first), then of the bits their symbols cost (the most first: what the prior did not
  // predict; with the context, predicted from every anchor); the kept count is the largest
  // whose estimated length fits the budget, shrunk if the real streams come out longer.
  StatusOr<std::vector<uint8_t>> EncodeSparse(Shape3 z, const Latents& l, std::vector<uint8_t> w_bytes,
                                              const std::vector<float>* priority) const {
    const size_t cells = static_cast<size_t>(l.y_shape.h) * l.y_shape.w;
    if (cells > 0xffff) return InvalidArgumentError("learned codec: the sparse form counts at most 65535 latent cells");
    std::vector<double> cell_bits(cells, 0.0);
    {
      const CodedY k = CodeY(l, nullptr);
      for (size_t i = 0; i < k.values.size(); ++i) cell_bits[i % cells] += compression::IdealBits(k.values[i], y_tables_[k.indexes[i]]);
    }
    std::vector<size_t> order(cells);
    for (size_t i = 0; i < cells; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      if (priority && (*priority)[a] != (*priority)[b]) return (*priority)[a] > (*priority)[b];
      return cell_bits[a] > cell_bits[b];
    });
    // Estimated length with the first k cells: fixed parts, the mask's ideal length, the
    // kept symbols' ideal length, and each stream's 8-byte state and last word.
    const double fixed = static_cast<double>(kContainerHeaderBytes + w_bytes.size() + kMaskHeaderBytes) + (context_ ? 3 : 2) * 12;
    auto estimate = [&](size_t k, double y_bits) {
      const CdfTable t = MaskTable(k, cells);
      const double mask_bits = static_cast<double>(k) * compression::IdealBits(1, t) +
                               static_cast<double>(cells - k) * compression::IdealBits(0, t);
      return fixed + (mask_bits + y_bits) / 8 * 1.01;
    };
    size_t kept = 0;
    double y_bits = 0;
    for (size_t k = 1; k <= cells; ++k) {
      y_bits += cell_bits[order[k - 1]];
      if (estimate(k, y_bits) <= static_cast<double>(budget_)) kept = k;
    }
    for (;;) {
      std::vector<uint8_t> keep(cells, 0);
      for (size_t k = 0; k < kept; ++k) keep[order[k]] = 1;
      V2V_ASSIGN_OR_RETURN(std::vector<uint8_t> out, WriteSparse(z, l, w_bytes, keep, kept));
      if (out.size() <= budget_ || kept == 0) {
        if (out.size() > MaxBytes(z)) return InternalError("learned codec: message above its own size bound");
        return out;
      }
      kept -= std::max<size_t>(1, kept / 50);
    }
  }

  StatusOr<std::vector<uint8_t>> WriteSparse(Shape3 z, const Latents& l, const std::vector<uint8_t>& w_bytes,
                                             const std::vector<uint8_t>& keep, size_t kept) const {
    const size_t cells = keep.size();
    const CdfTable table = MaskTable(kept, cells);
    RansEncoder mask;
    for (uint8_t k : keep) mask.Put(k, table);
    std::vector<uint8_t> mask_bytes;
    Put16(mask_bytes, budget_);
    Put16(mask_bytes, kept);
    const std::vector<uint8_t> mask_stream = mask.Finish();
    mask_bytes.insert(mask_bytes.end(), mask_stream.begin(), mask_stream.end());
    V2V_ASSIGN_OR_RETURN(std::vector<std::vector<uint8_t>> y_streams, YStreams(l, &keep));
    std::vector<std::vector<uint8_t>> sections = {w_bytes, std::move(mask_bytes)};
    for (auto& y : y_streams) sections.push_back(std::move(y));
    return WriteContainer(CodecId::kLearnedSparse, z, {l.y_shape, l.w_shape}, sections);
  }

  // A sparse message's cell mask (one flag per cell), checked against its kept count.
  static StatusOr<std::vector<uint8_t>> ReadMask(const uint8_t* m, size_t m_len, size_t cells) {
    if (m_len < kMaskHeaderBytes) return DataLossError("learned sparse bitstream: mask section truncated");
    const size_t kept = Get16(m + 2);
    if (kept > cells) return DataLossError("learned sparse bitstream: more cells kept than the latent has");
    const CdfTable table = MaskTable(kept, cells);
    RansDecoder mask(m + kMaskHeaderBytes, m_len - kMaskHeaderBytes);
    std::vector<uint8_t> keep(cells, 0);
    size_t ones = 0;
    for (size_t i = 0; i < cells; ++i) {
      V2V_ASSIGN_OR_RETURN(const int32_t v, mask.Get(table));
      if (v != 0 && v != 1) return DataLossError("learned sparse bitstream: mask symbol out of range");
      keep[i] = static_cast<uint8_t>(v);
      ones += static_cast<size_t>(v);
    }
    V2V_RETURN_IF_ERROR(mask.Finish());
    if (ones != kept) return DataLossError("learned sparse bitstream: mask does not match its kept count");
    return keep;
  }

  Status CheckZShape(int c, int h, int w) const {
    if (c != net_->config.z_channels || h % 4 != 0 || w % 4 != 0 || h <= 0 || w <= 0)
      return InvalidArgumentError("feature map " + std::to_string(c) + "x" + std::to_string(h) + "x" + std::to_string(w) +
                                  " does not fit this codec (needs " + std::to_string(net_->config.z_channels) +
                                  " channels, height and width divisible by 4)");
    return Status::Ok();
  }
  Shape3 YShape(Shape3 z) const {
    return {static_cast<uint16_t>(net_->config.y_channels), static_cast<uint16_t>(z.h / 2), static_cast<uint16_t>(z.w / 2)};
  }
  Shape3 WShape(Shape3 z) const {
    return {static_cast<uint16_t>(net_->config.w_channels), static_cast<uint16_t>(z.h / 4), static_cast<uint16_t>(z.w / 4)};
  }
  static std::vector<int32_t> ChannelIndexes(Shape3 s) {
    std::vector<int32_t> idx(static_cast<size_t>(s.Elements()));
    const size_t plane = static_cast<size_t>(s.h) * s.w;
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int32_t>(i / plane);
    return idx;
  }
  static Status CheckMagnitudes(const std::vector<int32_t>& v) {
    for (int32_t x : v)
      if (x > kMaxLatentMagnitude || x < -kMaxLatentMagnitude) return DataLossError("learned bitstream holds an absurd latent value");
    return Status::Ok();
  }

  StatusOr<Latents> Analyse(const FeatureMap& m) const {
    V2V_RETURN_IF_ERROR(m.Validate());
    V2V_RETURN_IF_ERROR(CheckZShape(m.channels, m.height, m.width));
    torch::NoGradGuard g;
    const torch::Tensor z = torch::from_blob(const_cast<float*>(m.data.data()), {1, m.channels, m.height, m.width});
    const torch::Tensor y = net_->Analysis(z);
    const torch::Tensor w = net_->HyperAnalysis(y);
    Latents l;
    l.y_shape = YShape(m.Shape());
    l.w_shape = WShape(m.Shape());
    l.w = RoundToInts(w);
    l.w_index = ChannelIndexes(l.w_shape);
    l.y = RoundToInts(y);
    if (context_) {
      const torch::Tensor yc = y.contiguous();
      l.y_real.assign(yc.data_ptr<float>(), yc.data_ptr<float>() + yc.numel());
      l.y_log_sigma = HyperSynthesisLogScale(hs_, l.w, l.w_shape.h, l.w_shape.w);
    } else {
      l.y_index = ScaleIndexes(hs_, l.w, l.w_shape.c, l.w_shape.h, l.w_shape.w);
    }
    return l;
  }

  mutable HyperpriorNet net_;  // forward passes are not const in libtorch
  std::vector<CdfTable> w_tables_, y_tables_;
  HyperSynthesisWeights hs_;
  Conv3x3Weights cx_;  // the checkerboard context c_x (empty without it)
  bool context_;
  size_t budget_ = 0;  // 0: the dense form
};

}  // namespace

StatusOr<std::unique_ptr<LearnedCodec>> LoadLearnedCodec(const std::string& given) {
  const std::string path = ResolveModelPath(given);
  try {
    torch::serialize::InputArchive in;
    in.load_from(path);
    torch::Tensor cfg;
    in.read("codec.config", cfg);
    cfg = cfg.to(torch::kInt64).contiguous();
    // Seven fields, or eight with the context flag (models without it have seven).
    if (cfg.dim() != 1 || (cfg.size(0) != 7 && cfg.size(0) != 8))
      return DataLossError("codec model " + path + " has a malformed config");
    HyperpriorConfig c;
    int* fields[] = {&c.z_channels, &c.y_channels, &c.w_channels, &c.analysis_hidden, &c.hyper_hidden, &c.hyper_synth_hidden,
                     &c.synth_hidden};
    for (int i = 0; i < 7; ++i) {
      const int64_t v = cfg[i].item<int64_t>();
      if (v < 1 || v > 1024) return DataLossError("codec model " + path + " has an absurd config");
      *fields[i] = static_cast<int>(v);
    }
    if (cfg.size(0) == 8) {
      const int64_t v = cfg[7].item<int64_t>();
      if (v != 0 && v != 1) return DataLossError("codec model " + path + " has an absurd context flag");
      c.context = static_cast<int>(v);
    }
    HyperpriorNet net(c);
    net->load(in);
    V2V_ASSIGN_OR_RETURN(std::vector<CdfTable> w_tables, ReadTables(in, "codec.w"));
    V2V_ASSIGN_OR_RETURN(std::vector<CdfTable> y_tables, ReadTables(in, "codec.y"));
    if (static_cast<int>(w_tables.size()) != c.w_channels || static_cast<int>(y_tables.size()) != kScaleLevels)
      return DataLossError("codec model " + path + " has the wrong number of tables");
    HyperSynthesisWeights hs{ConvWeightsOf(net->hs1), ConvWeightsOf(net->hs2)};
    V2V_RETURN_IF_ERROR(hs.Validate(c.w_channels, c.y_channels));
    Conv3x3Weights context;
    if (c.context) {
      context = ConvWeightsOf(net->cx);
      V2V_RETURN_IF_ERROR(ValidateConv3x3(context, c.y_channels, 2 * c.y_channels, "cx"));
    }
    return std::unique_ptr<LearnedCodec>(std::make_unique<HyperpriorCodec>(std::move(net), std::move(w_tables), std::move(y_tables),
                                                                           std::move(hs), std::move(context)));
  } catch (const std::exception& e) {
    return DataLossError("cannot load codec model " + path + ": " + std::string(e.what()).substr(0, 300));
  }
}

void SetTorchThreads(int threads) { at::set_num_threads(std::max(1, threads)); }

}  // namespace v2v::compression
