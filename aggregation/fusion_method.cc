#include "aggregation/fusion_method.h"

#include <time.h>

#include <cmath>
#include <filesystem>
#include <cstring>
#include <optional>

#include "aggregation/fused_pnp.h"
#include "core/model_paths.h"
#include "compression/draco_lidar_codec.h"
#include "compression/feature_codec.h"
#include "compression/learned/learned_codec.h"
#include "perception/int8_head.h"
#include "perception/targets.h"
#include "runtime/pose6.h"

namespace v2v::aggregation {
namespace {

using perception::ScoredDetection;

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

bool UsesV2VNet(Method m) { return Uses(m, Method::kV2VNet) || Uses(m, Method::kV2VNetCodec) || Uses(m, Method::kV2VNetQuant8); }

// The three backbones a vehicle's z can come from.
enum class Backbone : uint8_t { kSingle, kV2VNet, kLidar, kCount };

compression::FeatureMap ToMap(const torch::Tensor& z) {
  const torch::Tensor c = z.contiguous();
  return {static_cast<int>(c.size(1)), static_cast<int>(c.size(2)), static_cast<int>(c.size(3)),
          std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel())};
}

}  // namespace

static_assert(std::size(kStageNames) == static_cast<size_t>(Stage::kCount));

StageTimer::StageTimer(StageTimes* times, Stage s) : times_(times), stage_(s), t0_(times ? ThreadCpuMs() : 0) {}
StageTimer::~StageTimer() {
  if (!times_) return;
  times_->ms[static_cast<int>(stage_)] += ThreadCpuMs() - t0_;
  ++times_->runs[static_cast<int>(stage_)];
}

Status RememberEarlierSweeps(Receiver& rx, const VehicleSweeps& s, int64_t period_ns, int draco_bits) {
  for (size_t t = s.sweeps.size(); t-- > 1;) {
    V2V_ASSIGN_OR_RETURN(runtime::LidarFrame l, LidarMessage(s.sweeps[t], draco_bits));
    l.header.sender_id = static_cast<uint32_t>(s.actor);
    l.header.sweep_start_ns = s.start.ns() - period_ns * static_cast<int64_t>(t);
    l.header.pose = runtime::ToPose6(s.sweep_poses[t]);
    const runtime::AnyMessage any(std::move(l));
    rx.Remember({static_cast<uint32_t>(s.actor), 0, {}, {}, &any});
  }
  return Status::Ok();
}

StatusOr<runtime::LidarFrame> LidarMessage(const std::vector<perception::BevPoint>& points, int draco_bits) {
  std::vector<compression::LidarPoint> pts;
  pts.reserve(points.size());
  for (const auto& q : points) pts.push_back({q.x, q.y, q.z, q.intensity});
  compression::DracoOptions dopt;
  dopt.position_bits = draco_bits;
  runtime::LidarFrame l;
  V2V_ASSIGN_OR_RETURN(l.payload, compression::EncodeLidarDraco(pts, dopt));
  l.codec_id = static_cast<uint16_t>(runtime::LidarCodecId::kDraco);
  l.num_points = static_cast<uint32_t>(pts.size());
  return l;
}

bool ToAnyMessage(runtime::OutgoingMessage&& m, const runtime::FrameHeader& header, runtime::AnyMessage* out) {
  return std::visit(
      [&](auto&& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate>) {
          return false;
        } else {
          x.header = header;
          *out = std::move(x);
          return true;
        }
      },
      std::move(m));
}

runtime::FrameHeader NodeHeader(const VehicleSweeps& sender, int frame) {
  runtime::FrameHeader h;
  h.sender_id = static_cast<uint32_t>(sender.actor);
  h.seq = static_cast<uint64_t>(frame);
  h.sweep_start_ns = sender.start.ns();
  h.pose = runtime::ToPose6(sender.pose);
  return h;
}

runtime::FusedFrame InWindow(const runtime::FrameHeader& header, const runtime::AnyMessage* stamped, const Se2& receiver_pose,
                             int64_t delta_t_ns, const std::optional<runtime::Pose6>& localised) {
  const runtime::Pose6 pose = localised.value_or(header.pose);
  return {header.sender_id, delta_t_ns, pose, runtime::RelativePose6(receiver_pose, pose), stamped};
}

std::optional<runtime::FusedFrame> AsReceived(runtime::OutgoingMessage&& m, const runtime::FrameHeader& header,
                                              const Se2& receiver_pose, runtime::AnyMessage* slot, int64_t delta_t_ns,
                                              const std::optional<runtime::Pose6>& localised) {
  if (!ToAnyMessage(std::move(m), header, slot)) return std::nullopt;
  return InWindow(header, slot, receiver_pose, delta_t_ns, localised);
}

double MessageBytes(const runtime::OutgoingMessage& m) {
  if (const auto* f = std::get_if<runtime::FeatureFrame>(&m)) return static_cast<double>(f->bitstream.size());
  if (const auto* l = std::get_if<runtime::LidarFrame>(&m)) return static_cast<double>(l->payload.size());
  if (const auto* d = std::get_if<runtime::DetectionFrame>(&m))
    return kDetectionHeaderBytes + kDetectionBytes * static_cast<double>(d->detections.size());
  return 0;
}

// ---------------------------------------------------------------------------------------
struct MethodModels::Impl {
  MethodOptions o;
  perception::BevGrid grid;
  perception::PnpNet single{nullptr};
  perception::PnpNet lidar{nullptr};  // LiDAR Fusion's detector (the single network without one)
  FusedPnp fused{nullptr};
  perception::PnpNet v2vnet_single{nullptr};  // the frozen backbone of a V2VNet without its own
  Precision precision = Precision::kFloat32;
  // The output networks' int8 blocks (--precision int8 only), applied by SetPrecision(kInt8).
  std::shared_ptr<const perception::Int8Blocks> single_int8, lidar_int8, fused_int8;
  std::unique_ptr<compression::LearnedCodec> codec;
  // Torch-free and model-free: every feature receiver can decode it. (Raw float32 z is the
  // bare tensor on the wire: copied, no codec.)
  std::unique_ptr<compression::FeatureCodec> quant8 = compression::MakeQuantZstdCodec();

  // The output network a receiver of `method` detects with, and the weights file holding it.
  std::pair<perception::OutputNetwork, std::string> HeadOf(Method method) const {
    if (UsesV2VNet(method) && fused) return {fused->head, o.fusion_weights};
    if (method == Method::kLidar && !o.lidar_weights.empty()) return {lidar->head, o.lidar_weights};
    return {single->head, o.backbone_weights};
  }

  perception::LidarBackbone& BackboneOf(Backbone b) {
    return b == Backbone::kLidar ? lidar->backbone : b == Backbone::kV2VNet ? V2VNetBackbone(fused, v2vnet_single) : single->backbone;
  }
};

StatusOr<std::shared_ptr<MethodModels>> MethodModels::Load(const MethodOptions& o, const perception::BevGrid& grid,
                                                           const std::vector<Method>& methods) {
  if (o.draco_bits < 1 || o.draco_bits > 30) return InvalidArgumentError("Draco bits must be in 1..30");
  if (!(o.output_min_score >= 0 && o.output_min_score < 1))
    return InvalidArgumentError("Output Fusion's send score must be in [0, 1)");
  if (!(o.output_nms_iou > 0 && o.output_nms_iou < 1)) return InvalidArgumentError("Output Fusion's NMS IoU must be in (0, 1)");
  if (!(o.codec_object_score >= 0 && o.codec_object_score <= 1))
    return InvalidArgumentError("the codec's object score must be in [0, 1]");
  if (o.codec_object_score > 0 && o.codec_budget_bytes <= 0)
    return InvalidArgumentError("--codec-object-score ranks the cells of the sparse form: it needs --codec-budget");
  auto uses = [&](Method part) {
    for (Method m : methods)
      if (Uses(m, part) || (part == Method::kV2VNet && UsesV2VNet(m))) return true;
    return false;
  };
  std::shared_ptr<MethodModels> models(new MethodModels());
  models->impl_ = std::make_unique<Impl>();
  Impl& m = *models->impl_;
  m.o = o;
  m.grid = grid;
  V2V_ASSIGN_OR_RETURN(m.single, perception::LoadPnpNet(o.backbone_weights, grid, o.z_channels));
  m.lidar = m.single;
  bool lidar_receiver = false;
  for (Method x : methods) lidar_receiver |= x == Method::kLidar;
  if (lidar_receiver && !o.lidar_weights.empty()) {
    V2V_ASSIGN_OR_RETURN(m.lidar, perception::LoadPnpNet(o.lidar_weights, grid, o.z_channels));
  }
  if (uses(Method::kV2VNet)) {
    V2V_ASSIGN_OR_RETURN(m.fused, LoadFusedPnp(o.fusion_weights, grid));
    if (m.fused->v2vnet->config.z_channels != o.z_channels)
      return InvalidArgumentError("V2VNet model " + o.fusion_weights + " does not match z channels");
    m.fused->eval();
    if (!m.fused->backbone) {
      V2V_ASSIGN_OR_RETURN(m.v2vnet_single, perception::LoadPnpNet(o.v2vnet_backbone_weights, grid, o.z_channels));
      m.v2vnet_single->eval();
    }
  }
  if (uses(Method::kV2VNetCodec)) {
    V2V_ASSIGN_OR_RETURN(m.codec, compression::LoadLearnedCodec(o.codec_weights));
    if (m.codec->shape().z_channels != o.z_channels)
      return InvalidArgumentError("codec model " + o.codec_weights + " does not match z channels");
    m.codec->SetByteBudget(static_cast<size_t>(o.codec_budget_bytes));
  }
  m.single->eval();
  m.lidar->eval();
  V2V_ASSIGN_OR_RETURN(const Precision precision, ResolvePrecision(o.precision));
  if (precision == Precision::kInt8) {
    // Each method's own output network needs its calibration (a clear error, not a silent
    // float head); the others use theirs where one lies beside their weights.
    auto load = [](perception::OutputNetwork& head, const std::string& weights, bool required,
                   std::shared_ptr<const perception::Int8Blocks>& out) -> Status {
      const std::string path = ResolveModelPath(weights);
      const std::string calibration = perception::Int8CalibrationPath(path);
      if (!required && !std::filesystem::exists(calibration)) return Status::Ok();
      V2V_ASSIGN_OR_RETURN(const perception::Int8Calibration c, perception::LoadInt8Calibration(calibration, path));
      V2V_ASSIGN_OR_RETURN(out, perception::Int8Blocks::Make(*head, c));
      return Status::Ok();
    };
    const bool single_used = uses(Method::kNoFusion) || uses(Method::kOutput) || (uses(Method::kLidar) && o.lidar_weights.empty());
    V2V_RETURN_IF_ERROR(load(m.single->head, o.backbone_weights, single_used, m.single_int8));
    if (lidar_receiver && !o.lidar_weights.empty()) V2V_RETURN_IF_ERROR(load(m.lidar->head, o.lidar_weights, true, m.lidar_int8));
    if (m.fused) V2V_RETURN_IF_ERROR(load(m.fused->head, o.fusion_weights, true, m.fused_int8));
  }
  models->SetPrecision(precision);
  return models;
}

MethodModels::~MethodModels() = default;
const MethodOptions& MethodModels::options() const { return impl_->o; }
Precision MethodModels::precision() const { return impl_->precision; }

void MethodModels::SetPrecision(Precision p) {
  Impl& m = *impl_;
  m.precision = p;
  const Precision dense = FloatPart(p);
  auto set = [dense](auto& holder) {
    if (holder) perception::SetConvPrecision(*holder, dense);
  };
  set(m.single);
  set(m.lidar);
  set(m.fused);
  set(m.v2vnet_single);
  if (m.codec) m.codec->SetSynthesisPrecision(dense);
  const bool int8 = p == Precision::kInt8;
  m.single->head->int8 = int8 ? m.single_int8 : nullptr;
  if (m.lidar.get() != m.single.get()) m.lidar->head->int8 = int8 ? m.lidar_int8 : nullptr;
  if (m.fused) m.fused->head->int8 = int8 ? m.fused_int8 : nullptr;
}

void MethodModels::ObserveHeads(const std::shared_ptr<perception::Int8Observer>& observer, Method method) {
  Impl& m = *impl_;
  m.single->head->observer = nullptr;
  m.lidar->head->observer = nullptr;
  if (m.fused) m.fused->head->observer = nullptr;
  if (observer) m.HeadOf(method).first->observer = observer;
}

std::string MethodModels::HeadWeights(Method method) const { return impl_->HeadOf(method).second; }
const perception::BevGrid& MethodModels::grid() const { return impl_->grid; }

std::string MethodModels::V2VNetGraph() const {
  if (!impl_->fused) return "";
  const V2VNetConfig& c = impl_->fused->v2vnet->config;
  return std::string(c.full_graph ? "full graph (the paper's)" : "star around the receiver") + ", " + std::to_string(c.rounds) +
         " rounds";
}

// ---------------------------------------------------------------------------------------
struct Perception::Impl {
  std::shared_ptr<MethodModels> models;
  VehicleSweeps own;
  RotatedBox footprint;
  StageTimes* times = nullptr;
  std::optional<std::vector<float>> bev;
  torch::Tensor z[static_cast<int>(Backbone::kCount)];
  // The single-vehicle network's detections on its own z: an Output Fusion vehicle publishes
  // them and, when it receives nothing else, fuses with them; computed once.
  std::optional<std::vector<ScoredDetection>> single_detections;

  MethodModels::Impl& M() { return models->impl(); }

  const std::vector<float>& Bev() {
    if (!bev) {
      StageTimer t(times, Stage::kVoxelize);
      bev = VoxelizeOwn(M().grid, own);
    }
    return *bev;
  }

  torch::Tensor Forward(Backbone b, const std::vector<float>& input) {
    StageTimer t(times, Stage::kBackbone);
    const perception::BevGrid& g = M().grid;
    const torch::Tensor x = torch::from_blob(const_cast<float*>(input.data()), {1, g.Channels(), g.Rows(), g.Cols()});
    return M().BackboneOf(b)->forward(x).contiguous();
  }

  const torch::Tensor& Z(Backbone b) {
    torch::Tensor& slot = z[static_cast<int>(b)];
    if (!slot.defined()) slot = Forward(b, Bev());
    return slot;
  }

  std::vector<ScoredDetection> Detect(perception::OutputNetwork& head, const torch::Tensor& zz) {
    StageTimer t(times, Stage::kHead);
    perception::DecodeOptions d;
    d.own_footprint = footprint;
    return perception::DetectOnZ(M().grid, head, zz, d);
  }

  const std::vector<ScoredDetection>& SingleDetections() {
    if (!single_detections) single_detections = Detect(M().single->head, Z(Backbone::kSingle));
    return *single_detections;
  }

  // One value per latent cell of the learned codec (2 x 2 cells of z, raster order): 1 where
  // V2VNet's own-only detection score (its output network on this vehicle's z alone, as a
  // receiver with no messages computes it) reaches `min_score` in any of its z cells, else 0.
  std::vector<float> ObjectCells(double min_score) {
    torch::NoGradGuard no_grad;
    MethodModels::Impl& m = M();
    // Charged to the encode stage by Publish, whose part of the message it is.
    const torch::Tensor own = m.fused->v2vnet->forward(Z(Backbone::kV2VNet), {});
    const torch::Tensor score = torch::max_pool2d(torch::sigmoid(m.fused->head->forward(own).score_logits), 2, 2);
    const torch::Tensor hit = (score >= min_score).to(torch::kFloat32).contiguous();
    const float* p = hit.data_ptr<float>();
    return std::vector<float>(p, p + hit.numel());
  }
};

Perception::Perception(std::shared_ptr<MethodModels> models, VehicleSweeps own, const RotatedBox& footprint, StageTimes* times)
    : impl_(std::make_unique<Impl>()) {
  impl_->models = std::move(models);
  impl_->own = std::move(own);
  impl_->footprint = footprint;
  impl_->times = times;
}
Perception::~Perception() = default;
Perception::Perception(Perception&&) noexcept = default;
Perception& Perception::operator=(Perception&&) noexcept = default;
const VehicleSweeps& Perception::sweeps() const { return impl_->own; }
const RotatedBox& Perception::footprint() const { return impl_->footprint; }

// The backbone whose z a receiver of `m` detects on.
static Backbone ReceiverBackbone(Method m) {
  return m == Method::kLidar ? Backbone::kLidar : UsesV2VNet(m) ? Backbone::kV2VNet : Backbone::kSingle;
}

void Perception::Prepare(Method m) {
  torch::NoGradGuard no_grad;
  impl_->Z(ReceiverBackbone(m));
}

StatusOr<runtime::OutgoingMessage> Perception::Publish(Method kind) {
  torch::NoGradGuard no_grad;
  Impl& p = *impl_;
  MethodModels::Impl& m = p.M();
  switch (kind) {
    case Method::kNoFusion:
      return runtime::OutgoingMessage();
    case Method::kMixed:
      return InvalidArgumentError("Publish: resolve a mixed vehicle's message kind with SendKind first");
    case Method::kOutput: {
      // The single-vehicle network's own detections, off its own footprint, above the send threshold.
      runtime::DetectionFrame d;
      for (const ScoredDetection& s : OutputMessage(p.SingleDetections(), m.o.output_min_score))
        d.detections.push_back(ToWire(s));
      return runtime::OutgoingMessage(std::move(d));
    }
    case Method::kLidar: {
      StageTimer t(p.times, Stage::kEncode);
      V2V_ASSIGN_OR_RETURN(runtime::LidarFrame l, LidarMessage(p.own.sweeps[0], m.o.draco_bits));
      return runtime::OutgoingMessage(std::move(l));
    }
    case Method::kV2VNet:
    case Method::kV2VNetQuant8:
    case Method::kV2VNetCodec: {
      // z of the backbone V2VNet was trained on (fused_pnp.h).
      const torch::Tensor& z = p.Z(Backbone::kV2VNet);
      StageTimer t(p.times, Stage::kEncode);
      runtime::FeatureFrame f;
      f.channels = static_cast<uint32_t>(z.size(1));
      f.height = static_cast<uint32_t>(z.size(2));
      f.width = static_cast<uint32_t>(z.size(3));
      if (kind == Method::kV2VNet) {
        // Raw float32 on the wire is the bare little-endian tensor (validation checks C*H*W*4).
        f.codec_id = static_cast<uint16_t>(runtime::FeatureCodecId::kRawFloat32);
        f.bitstream.resize(static_cast<size_t>(z.numel()) * sizeof(float));
        std::memcpy(f.bitstream.data(), z.data_ptr<float>(), f.bitstream.size());
      } else if (kind == Method::kV2VNetCodec) {
        if (!m.codec) return FailedPreconditionError("Publish: no learned codec loaded");
        // The container's codec id is the wire's (kLearnedHyperprior, or kLearnedSparse with a budget).
        f.codec_id = static_cast<uint16_t>(m.codec->id());
        if (m.o.codec_object_score > 0 && m.codec->byte_budget() > 0) {
          V2V_ASSIGN_OR_RETURN(f.bitstream, m.codec->EncodeRanked(ToMap(z), p.ObjectCells(m.o.codec_object_score)));
        } else {
          V2V_ASSIGN_OR_RETURN(f.bitstream, m.codec->Encode(ToMap(z)));
        }
      } else {
        f.codec_id = static_cast<uint16_t>(runtime::FeatureCodecId::kQuantZstd);
        V2V_ASSIGN_OR_RETURN(f.bitstream, m.quant8->Encode(ToMap(z)));
      }
      return runtime::OutgoingMessage(std::move(f));
    }
  }
  return runtime::OutgoingMessage();
}

// ---------------------------------------------------------------------------------------
// Either form of the learned codec (dense, or sparse under a byte budget): one decoder reads both.
static bool IsLearned(uint16_t codec_id) {
  return codec_id == static_cast<uint16_t>(runtime::FeatureCodecId::kLearnedHyperprior) ||
         codec_id == static_cast<uint16_t>(runtime::FeatureCodecId::kLearnedSparse);
}

struct Receiver::Impl {
  Method method;
  std::shared_ptr<MethodModels> models;
  int64_t period_ns;
  StageTimes* times;
  std::map<std::string, uint64_t> rejected;
  // LiDAR senders' decoded sweeps: sender -> start -> (points in its frame, reported pose).
  std::map<uint32_t, std::map<int64_t, std::pair<std::vector<perception::BevPoint>, Se2>>> lidar_history;

  MethodModels::Impl& M() { return models->impl(); }
  void Reject(const std::string& why) { ++rejected[why]; }

  // A FeatureFrame's ẑ shaped like the receiver's z, or nothing (counted).
  // window: the only cells the receiver reads (V2VNetImpl::SenderCellsRead), or every cell.
  std::optional<torch::Tensor> DecodeFeatures(const runtime::FeatureFrame& f, const torch::IntArrayRef shape,
                                              const std::optional<SenderCells>& window) {
    StageTimer t(times, Stage::kDecode);
    MethodModels::Impl& m = M();
    if (f.channels != shape[1] || f.height != shape[2] || f.width != shape[3]) return Reject("feature_shape"), std::nullopt;
    const int64_t numel = shape[1] * shape[2] * shape[3];
    if (f.codec_id == static_cast<uint16_t>(runtime::FeatureCodecId::kRawFloat32)) {
      if (f.bitstream.size() != static_cast<size_t>(numel) * sizeof(float)) return Reject("feature_shape"), std::nullopt;
      torch::Tensor z = torch::empty(shape);
      std::memcpy(z.data_ptr<float>(), f.bitstream.data(), f.bitstream.size());
      if (!torch::isfinite(z).all().item<bool>()) return Reject("feature_not_finite"), std::nullopt;
      return z;
    }
    const bool is_quant8 = f.codec_id == static_cast<uint16_t>(runtime::FeatureCodecId::kQuantZstd);
    if (!is_quant8 && (!IsLearned(f.codec_id) || !m.codec))
      return Reject("feature_codec_unavailable"), std::nullopt;
    const compression::FeatureCodec& codec = is_quant8 ? *m.quant8 : *m.codec;
    StatusOr<compression::FeatureMap> map =
        window ? codec.DecodeWindow(f.bitstream.data(), f.bitstream.size(),
                                    {static_cast<int>(window->r0), static_cast<int>(window->rows), static_cast<int>(window->c0),
                                     static_cast<int>(window->cols)})
               : codec.Decode(f.bitstream.data(), f.bitstream.size());
    if (!map.ok()) return Reject("feature_decode"), std::nullopt;
    if (map->channels != shape[1] || map->height != shape[2] || map->width != shape[3])
      return Reject("feature_shape"), std::nullopt;
    return torch::from_blob(map->data.data(), shape).clone();
  }

  // Decodes a LiDAR message into its sender's history (once per sweep); false if it cannot.
  bool Hear(uint32_t sender, const runtime::LidarFrame& l) {
    StageTimer t(times, Stage::kDecode);
    auto& hist = lidar_history[sender];
    const int64_t start = l.header.sweep_start_ns;
    if (hist.count(start)) return true;
    if (l.codec_id != static_cast<uint16_t>(runtime::LidarCodecId::kDraco)) return Reject("lidar_codec_unavailable"), false;
    StatusOr<std::vector<compression::LidarPoint>> pts = compression::DecodeLidarDraco(l.payload.data(), l.payload.size());
    if (!pts.ok()) return Reject("lidar_decode"), false;
    std::vector<perception::BevPoint> b;
    b.reserve(pts->size());
    for (const auto& p : *pts) b.push_back({p.x, p.y, p.z, p.intensity});
    hist[start] = {std::move(b), runtime::ToSe2(l.header.pose)};
    hist.erase(hist.begin(), hist.lower_bound(start - period_ns * (M().grid.past_sweeps + 5)));
    return true;
  }

  // A LiDAR sender's sweeps (this message's and its earlier ones, as received) for VoxelizeMerged.
  VehicleSweeps SweepsOf(uint32_t sender, int64_t start) {
    auto& hist = lidar_history[sender];
    VehicleSweeps v;
    v.actor = static_cast<int>(sender);
    v.start = SimTime::FromNanoseconds(start);
    v.pose = hist[start].second;
    for (int k = 0; k < M().grid.past_sweeps; ++k) {
      auto it = hist.find(start - period_ns * k);
      v.sweeps.push_back(it == hist.end() ? std::vector<perception::BevPoint>() : it->second.first);
      v.sweep_poses.push_back(it == hist.end() ? v.pose : it->second.second);
    }
    return v;
  }
};

Receiver::Receiver(Method method, std::shared_ptr<MethodModels> models, int64_t sweep_period_ns, StageTimes* times)
    : impl_(std::make_unique<Impl>()) {
  impl_->method = method;
  impl_->models = std::move(models);
  impl_->period_ns = sweep_period_ns;
  impl_->times = times;
}
Receiver::~Receiver() = default;
Receiver::Receiver(Receiver&&) noexcept = default;
Method Receiver::method() const { return impl_->method; }
const std::map<std::string, uint64_t>& Receiver::rejections() const { return impl_->rejected; }

runtime::RejectReason Receiver::Admit(const runtime::AnyMessage& msg) const {
  const auto* f = std::get_if<runtime::FeatureFrame>(&msg);
  if (!f || !UsesV2VNet(impl_->method)) return runtime::RejectReason::kNone;
  MethodModels::Impl& m = impl_->M();
  if (f->channels != static_cast<uint32_t>(m.o.z_channels) || f->height != static_cast<uint32_t>(m.grid.OutRows()) ||
      f->width != static_cast<uint32_t>(m.grid.OutCols()))
    return runtime::RejectReason::kBadShape;
  const compression::Shape3 shape{static_cast<uint16_t>(f->channels), static_cast<uint16_t>(f->height),
                                  static_cast<uint16_t>(f->width)};
  const compression::FeatureCodec* codec = nullptr;
  if (IsLearned(f->codec_id)) codec = m.codec.get();
  if (f->codec_id == static_cast<uint16_t>(runtime::FeatureCodecId::kQuantZstd)) codec = m.quant8.get();
  if (codec) {
    const size_t max_bytes = codec->MaxBytes(shape);
    if (max_bytes == 0) return runtime::RejectReason::kBadShape;  // a shape this codec cannot code
    if (f->bitstream.size() > max_bytes) return runtime::RejectReason::kTooLarge;
  }
  return runtime::RejectReason::kNone;
}

void Receiver::Remember(const runtime::FusedFrame& in) {
  if (const auto* l = in.message ? std::get_if<runtime::LidarFrame>(in.message) : nullptr) impl_->Hear(in.sender, *l);
}

StatusOr<std::vector<ScoredDetection>> Receiver::Fuse(Perception& self_in, const std::vector<runtime::FusedFrame>& inputs) {
  torch::NoGradGuard no_grad;
  Impl& r = *impl_;
  MethodModels::Impl& m = r.M();
  Perception::Impl& self = self_in.impl();
  const Method method = r.method;
  const bool v2vnet = UsesV2VNet(method);
  if (v2vnet && !m.fused) return FailedPreconditionError("Receiver: no V2VNet model loaded");
  const Backbone own_backbone = ReceiverBackbone(method);

  std::vector<VehicleSweeps> lidar;
  std::vector<Se2> lidar_told;
  std::vector<SenderInput> features;
  std::vector<SenderDetections> outputs;
  for (const runtime::FusedFrame& in : inputs) {
    if (method == Method::kNoFusion) {
      r.Reject("no_fusion");
      continue;
    }
    const double dt_s = static_cast<double>(in.delta_t_ns) * 1e-9;
    const Se2 T_k_i = runtime::ToSe2(in.relative_pose);
    if (in.message == nullptr) {
      r.Reject("unknown_message");
    } else if (const auto* f = std::get_if<runtime::FeatureFrame>(in.message)) {
      if (!v2vnet) {
        r.Reject("features_without_v2vnet");
        continue;
      }
      // Only the sender cells V2VNet will read are synthesised (star topology).
      std::shared_ptr<const WarpSampling> sampling;
      if (auto z = r.DecodeFeatures(*f, self.Z(Backbone::kV2VNet).sizes(), m.fused->v2vnet->SenderCellsRead(T_k_i, &sampling)))
        features.push_back({*z, dt_s, T_k_i, std::move(sampling)});
    } else if (const auto* l = std::get_if<runtime::LidarFrame>(in.message)) {
      if (r.Hear(in.sender, *l)) {
        lidar.push_back(r.SweepsOf(in.sender, l->header.sweep_start_ns));
        lidar_told.push_back(runtime::ToSe2(in.sender_pose));
      }
    } else if (const auto* d = std::get_if<runtime::DetectionFrame>(in.message)) {
      SenderDetections s{{}, T_k_i, dt_s};
      for (const runtime::Detection& w : d->detections) s.detections.push_back(FromWire(w));
      outputs.push_back(std::move(s));
    } else {
      r.Reject("unknown_message");
    }
  }
  // LiDAR into the BEV, features through V2VNet, outputs merged last.
  torch::Tensor z;
  if (!lidar.empty()) {
    std::vector<const VehicleSweeps*> ptrs;
    for (const VehicleSweeps& v : lidar) ptrs.push_back(&v);
    std::vector<float> bev;
    {
      StageTimer t(r.times, Stage::kVoxelize);
      bev = VoxelizeMerged(m.grid, self.own, ptrs, lidar_told);
    }
    z = self.Forward(own_backbone, bev);
  } else {
    z = self.Z(own_backbone);
  }
  std::vector<ScoredDetection> dets;
  if (v2vnet) {
    AggregationStats st;
    {
      StageTimer t(r.times, Stage::kAggregate);
      z = m.fused->v2vnet->forward(z, features, &st);
    }
    for (int k = 0; k < static_cast<int>(SenderRejection::kCount); ++k)
      if (st.rejected[k])
        r.rejected[std::string("v2vnet_") + SenderRejectionName(static_cast<SenderRejection>(k))] += static_cast<uint64_t>(st.rejected[k]);
    dets = self.Detect(m.fused->head, z);
  } else if (method == Method::kLidar) {
    dets = self.Detect(m.lidar->head, z);
  } else {
    dets = lidar.empty() ? self.SingleDetections() : self.Detect(m.single->head, z);
  }
  if (!outputs.empty()) {
    StageTimer t(r.times, Stage::kAggregate);
    OutputFusionOptions f;
    f.nms_iou = m.o.output_nms_iou;
    f.own_footprint = self.footprint;
    dets = FuseOutputs(dets, outputs, f);
  }
  return dets;
}

}  // namespace v2v::aggregation
