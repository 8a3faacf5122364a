#include "perception/int8_head.h"

#include <ATen/native/quantized/PackedParams.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/crc32c.h"
#include "perception/pnp_net.h"
#include "tensor/onednn_conv.h"

namespace v2v::perception {
namespace {

using Packed = c10::intrusive_ptr<ConvPackedParamsBase<2>>;
constexpr const char* kFormat = "v2v int8 calibration 1";

// torch's quantized ops have no C++ API in this libtorch: called through the dispatcher.
Packed Prepack(const torch::Tensor& w_float, const torch::Tensor& bias, int64_t padding, int64_t dilation) {
  static const auto op = c10::Dispatcher::singleton()
                             .findSchemaOrThrow("quantized::conv2d_prepack", "")
                             .typed<Packed(at::Tensor, c10::optional<at::Tensor>, c10::List<int64_t>, c10::List<int64_t>,
                                           c10::List<int64_t>, int64_t)>();
  const torch::Tensor w = w_float.contiguous();
  const torch::Tensor scales = (w.abs().amax({1, 2, 3}) / 127.0).clamp_min(1e-12).to(torch::kDouble);
  const torch::Tensor wq = torch::quantize_per_channel(w, scales, torch::zeros({w.size(0)}, torch::kLong), 0, torch::kQInt8);
  return op.call(wq, bias.defined() ? c10::optional<at::Tensor>(bias.contiguous()) : c10::nullopt, c10::List<int64_t>({1, 1}),
                 c10::List<int64_t>({padding, padding}), c10::List<int64_t>({dilation, dilation}), 1);
}

torch::Tensor QConv(const torch::Tensor& x, const Packed& w, double scale, int64_t zero_point, bool relu) {
  using Fn = at::Tensor(at::Tensor, const Packed&, double, int64_t);
  static const auto conv = c10::Dispatcher::singleton().findSchemaOrThrow("quantized::conv2d", "new").typed<Fn>();
  static const auto conv_relu = c10::Dispatcher::singleton().findSchemaOrThrow("quantized::conv2d_relu", "new").typed<Fn>();
  return relu ? conv_relu.call(x, w, scale, zero_point) : conv.call(x, w, scale, zero_point);
}

torch::Tensor QAddRelu(const torch::Tensor& a, const torch::Tensor& b, double scale, int64_t zero_point) {
  static const auto op = c10::Dispatcher::singleton()
                             .findSchemaOrThrow("quantized::add_relu", "")
                             .typed<at::Tensor(at::Tensor, at::Tensor, double, int64_t)>();
  return op.call(a, b, scale, zero_point);
}

// z (N x C x H x W, float32) -> quint8 in channels-last order, the layout oneDNN's int8
// convs read (an NCHW input is reordered by every conv). By hand because torch's
// quantize_per_tensor and dequantize cost ~0.8 and ~0.4 ms on a 64 x 100 x 40 map here, a
// quarter of the int8 blocks' time; these loops vectorise.
torch::Tensor QuantizeChannelsLast(const torch::Tensor& z, double scale, int64_t zero_point) {
  const torch::Tensor x = z.contiguous();
  const int64_t n = x.size(0), c = x.size(1), hw = x.size(2) * x.size(3);
  torch::Tensor q = torch::empty({n, x.size(2), x.size(3), c}, torch::kByte);
  const float inv = static_cast<float>(1.0 / scale), zp = static_cast<float>(zero_point);
  const float* src = x.data_ptr<float>();
  uint8_t* dst = q.data_ptr<uint8_t>();
  for (int64_t b = 0; b < n; ++b)
    for (int64_t ch = 0; ch < c; ++ch) {
      const float* in = src + (b * c + ch) * hw;
      uint8_t* out = dst + b * hw * c + ch;
      for (int64_t i = 0; i < hw; ++i) {
        const float v = std::min(255.0f, std::max(0.0f, in[i] * inv + zp));
        out[i * c] = static_cast<uint8_t>(v + 0.5f);  // round half up; v >= 0
      }
    }
  return at::_make_per_tensor_quantized_tensor(q.permute({0, 3, 1, 2}), scale, zero_point);
}

// The inverse, into a contiguous (NCHW) float32 tensor.
torch::Tensor DequantizeToContiguous(const torch::Tensor& q) {
  const torch::Tensor r = q.int_repr().contiguous(at::MemoryFormat::ChannelsLast);
  const int64_t n = r.size(0), c = r.size(1), hw = r.size(2) * r.size(3);
  const float scale = static_cast<float>(q.q_scale()), zp = static_cast<float>(q.q_zero_point());
  torch::Tensor out = torch::empty({n, c, r.size(2), r.size(3)}, torch::kFloat32);
  const uint8_t* src = r.data_ptr<uint8_t>();
  float* dst = out.data_ptr<float>();
  for (int64_t b = 0; b < n; ++b)
    for (int64_t ch = 0; ch < c; ++ch) {
      const uint8_t* in = src + b * hw * c + ch;
      float* o = dst + (b * c + ch) * hw;
      for (int64_t i = 0; i < hw; ++i) o[i] = (static_cast<float>(in[i * c]) - zp) * scale;
    }
  return out;
}

nlohmann::json RangeJson(const ActivationRange& r) { return nlohmann::json::array({r.lo, r.hi}); }

StatusOr<ActivationRange> RangeFrom(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
    return InvalidArgumentError("int8 calibration: " + what + " must be [lo, hi]");
  ActivationRange r;
  r.lo = j[0].get<float>();
  r.hi = j[1].get<float>();
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi) || r.lo > 0 || r.hi < 0 || !(r.hi > r.lo))
    return InvalidArgumentError("int8 calibration: " + what + " must be finite with lo <= 0 <= hi, lo < hi");
  return r;
}

}  // namespace

void ActivationRange::Add(const torch::Tensor& t) {
  const auto [mn, mx] = torch::aminmax(t.detach());
  lo = std::min(lo, mn.item<float>());
  hi = std::max(hi, mx.item<float>());
}
double ActivationRange::Scale() const { return std::max<double>(static_cast<double>(hi) - lo, 1e-8) / 255.0; }
int64_t ActivationRange::ZeroPoint() const {
  return std::clamp<int64_t>(std::llround(-static_cast<double>(lo) / Scale()), 0, 255);
}

std::string Int8CalibrationPath(const std::string& weights_path) {
  const size_t slash = weights_path.find_last_of('/');
  const size_t dot = weights_path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_ext ? weights_path.substr(0, dot) : weights_path) + ".int8.json";
}

StatusOr<uint32_t> FileCrc32c(const std::string& path) {
  V2V_ASSIGN_OR_RETURN(const std::string bytes, ReadFile(path));
  return Crc32c(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

Status SaveInt8Calibration(const Int8Calibration& c, const std::string& path) {
  nlohmann::json j;
  j["format"] = kFormat;
  j["weights"] = c.weights;
  j["weights_crc32c"] = c.weights_crc32c;
  j["frames"] = c.frames;
  j["measured_with"] = c.measured_with;
  j["blocks"] = nlohmann::json::array();
  for (const Int8Calibration::Block& b : c.blocks)
    j["blocks"].push_back({{"in", RangeJson(b.in)}, {"branches", RangeJson(b.branches)}, {"project", RangeJson(b.project)},
                           {"out", RangeJson(b.out)}});
  return WriteFileAtomically(path, j.dump(1) + "\n");
}

StatusOr<Int8Calibration> LoadInt8Calibration(const std::string& path, const std::string& weights_path) {
  std::ifstream f(path);
  if (!f) return NotFoundError("no int8 calibration " + path + " (measure it: v2v eval --method M --split val --calibrate-int8 " + path + ")");
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || !j.contains("format") || j["format"] != kFormat || !j.contains("blocks") || !j["blocks"].is_array() ||
      !j.contains("weights_crc32c") || !j["weights_crc32c"].is_number_unsigned())
    return InvalidArgumentError("int8 calibration " + path + " is not a \"" + kFormat + "\" file");
  auto text = [&j](const char* key) { return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string(); };
  Int8Calibration c;
  c.weights = text("weights");
  c.weights_crc32c = j["weights_crc32c"].get<uint32_t>();
  c.frames = j.contains("frames") && j["frames"].is_number_integer() ? j["frames"].get<int64_t>() : 0;
  c.measured_with = text("measured_with");
  for (size_t i = 0; i < j["blocks"].size(); ++i) {
    const nlohmann::json& b = j["blocks"][i];
    const std::string at = "block " + std::to_string(i) + " ";
    if (!b.is_object()) return InvalidArgumentError("int8 calibration " + path + ": " + at + "is not an object");
    Int8Calibration::Block r;
    auto field = [&b](const char* key) { return b.contains(key) ? b[key] : nlohmann::json(); };
    V2V_ASSIGN_OR_RETURN(r.in, RangeFrom(field("in"), at + "in"));
    V2V_ASSIGN_OR_RETURN(r.branches, RangeFrom(field("branches"), at + "branches"));
    V2V_ASSIGN_OR_RETURN(r.project, RangeFrom(field("project"), at + "project"));
    V2V_ASSIGN_OR_RETURN(r.out, RangeFrom(field("out"), at + "out"));
    c.blocks.push_back(r);
  }
  V2V_ASSIGN_OR_RETURN(const uint32_t crc, FileCrc32c(weights_path));
  if (crc != c.weights_crc32c)
    return FailedPreconditionError("int8 calibration " + path + " was measured on other weights than " + weights_path +
                                   " (CRC-32C differs): measure it again");
  return c;
}

void Int8Observer::Record(size_t block, const torch::Tensor& in, const std::array<torch::Tensor, 3>& branches,
                          const torch::Tensor& project, const torch::Tensor& out) {
  std::lock_guard<std::mutex> lock(mu_);
  if (ranges_.blocks.size() <= block) ranges_.blocks.resize(block + 1);
  Int8Calibration::Block& b = ranges_.blocks[block];
  b.in.Add(in);
  for (const torch::Tensor& t : branches) b.branches.Add(t);
  b.project.Add(project);
  b.out.Add(out);
  if (block == 0) ++ranges_.frames;
}

Int8Calibration Int8Observer::Ranges() const {
  std::lock_guard<std::mutex> lock(mu_);
  return ranges_;
}

struct Int8Blocks::Block {
  Packed b1, b3, b5, project;
  double branch_scale = 1, project_scale = 1, out_scale = 1;
  int64_t branch_zero_point = 0, project_zero_point = 0, out_zero_point = 0;
};
Int8Blocks::~Int8Blocks() = default;

StatusOr<std::shared_ptr<const Int8Blocks>> Int8Blocks::Make(const OutputNetworkImpl& head, const Int8Calibration& c) {
  const std::vector<at::QEngine> engines = at::globalContext().supportedQEngines();
  if (std::find(engines.begin(), engines.end(), at::QEngine::ONEDNN) == engines.end())
    return FailedPreconditionError("int8 inference needs torch's oneDNN quantized engine, which this libtorch lacks");
  if (c.blocks.size() != head.blocks->size())
    return InvalidArgumentError("int8 calibration has " + std::to_string(c.blocks.size()) + " blocks, the output network " +
                                std::to_string(head.blocks->size()));
  // The engine is chosen when weights are packed (process-wide; the packed weights then run on it).
  at::globalContext().setQEngine(at::QEngine::ONEDNN);
  torch::NoGradGuard ng;
  std::shared_ptr<Int8Blocks> q(new Int8Blocks());
  q->in_scale_ = c.blocks[0].in.Scale();
  q->in_zero_point_ = c.blocks[0].in.ZeroPoint();
  auto folded = [](const ConvBnReluImpl& cbr) {
    const auto [w, b] = tensor::FoldedConvBn(*cbr.conv, cbr.bn.get());
    const int64_t dilation = (*cbr.conv->options.dilation())[0];
    return Prepack(w, b, dilation, dilation);  // 3 x 3, padding = dilation (ConvBnReluImpl)
  };
  for (size_t i = 0; i < c.blocks.size(); ++i) {
    const auto* block = head.blocks->ptr(i)->as<InceptionBlockImpl>();
    if (block == nullptr) return InternalError("output network block " + std::to_string(i) + " is not an Inception block");
    auto b = std::make_unique<Block>();
    b->b1 = folded(*block->b1);
    b->b3 = folded(*block->b3);
    b->b5 = folded(*block->b5);
    b->project = Prepack(block->project->weight, block->project->bias, 0, 1);
    const Int8Calibration::Block& r = c.blocks[i];
    b->branch_scale = r.branches.Scale();
    b->branch_zero_point = r.branches.ZeroPoint();
    b->project_scale = r.project.Scale();
    b->project_zero_point = r.project.ZeroPoint();
    b->out_scale = r.out.Scale();
    b->out_zero_point = r.out.ZeroPoint();
    q->blocks_.push_back(std::move(b));
  }
  return std::shared_ptr<const Int8Blocks>(std::move(q));
}

torch::Tensor Int8Blocks::Forward(const torch::Tensor& z) const {
  torch::Tensor x = QuantizeChannelsLast(z, in_scale_, in_zero_point_);
  for (const std::unique_ptr<Block>& b : blocks_) {
    // The three branches share one scale, so their concatenation is a copy.
    const torch::Tensor branches = torch::cat({QConv(x, b->b1, b->branch_scale, b->branch_zero_point, true),
                                               QConv(x, b->b3, b->branch_scale, b->branch_zero_point, true),
                                               QConv(x, b->b5, b->branch_scale, b->branch_zero_point, true)},
                                              1);
    const torch::Tensor p = QConv(branches, b->project, b->project_scale, b->project_zero_point, false);
    x = QAddRelu(p, x, b->out_scale, b->out_zero_point);
  }
  return DequantizeToContiguous(x);
}

}  // namespace v2v::perception
