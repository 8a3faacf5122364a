#include "aggregation/train/v2vnet_trainer.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "aggregation/fused_pnp.h"
#include "aggregation/train/fusion_example.h"
#include "compression/learned/learned_codec.h"
#include "core/model_paths.h"
#include "perception/targets.h"
#include "perception/train/checkpoint.h"
#include "perception/train/training_loop.h"
#include "perception/train/weight_average.h"
#include "sim/random.h"
#include "sim/sdv_selection.h"

namespace v2v::aggregation {
namespace {

namespace fs = std::filesystem;

struct CachedExample {
  torch::Tensor z;     // (1 + senders) x C x H x W, float16; row 0 is the receiver
  torch::Tensor bits;  // "joint" instead: (1 + senders) x (C_in H W / 8) uint8, the BEV occupancy
  std::vector<Se2> T_k_i;
  std::vector<double> dt_s;
  torch::Tensor cls, box, fcst;  // 1 x ... targets of the receiver
};

torch::Tensor FromVector(const std::vector<float>& v, std::initializer_list<int64_t> shape) {
  return torch::from_blob(const_cast<float*>(v.data()), shape).clone();
}

// `to` takes `from`'s parameters and buffers (same architecture).
void CopyWeights(torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard ng;
  auto src = from.named_parameters(true);
  for (auto& p : to.named_parameters(true)) p.value().copy_(src[p.key()]);
  auto srcb = from.named_buffers(true);
  for (auto& b : to.named_buffers(true)) b.value().copy_(srcb[b.key()]);
}

// The occupancy is 0/1 (perception::Voxelize), so a bit per voxel keeps it exactly: value i
// is bit i % 8 of byte i / 8.
void PackOccupancy(const std::vector<float>& bev, uint8_t* out) {
  std::memset(out, 0, bev.size() / 8);
  for (size_t i = 0; i < bev.size(); ++i)
    if (bev[i] != 0.0f) out[i / 8] = static_cast<uint8_t>(out[i / 8] | (1u << (i % 8)));
}

// rows of `bits` (N x bytes) -> N x C x H x W float.
torch::Tensor UnpackOccupancy(const perception::BevGrid& g, const torch::Tensor& bits) {
  const torch::Tensor shifts = torch::arange(8, torch::kUInt8);
  return torch::bitwise_and(torch::bitwise_right_shift(bits.unsqueeze(-1), shifts), 1)
      .to(torch::kFloat32)
      .reshape({bits.size(0), g.Channels(), g.Rows(), g.Cols()});
}

// Which of `avail` senders an example connects, from the hash h: their count uniform in
// [0, min(avail, 6)], then a uniform subset (a Fisher-Yates shuffle's first ones).
std::vector<int> PickSenders(uint64_t h, int avail) {
  const int n = static_cast<int>((h >> 20) % static_cast<uint64_t>(std::min(avail, 6) + 1));
  std::vector<int> order(static_cast<size_t>(avail));
  for (int i = 0; i < avail; ++i) order[static_cast<size_t>(i)] = i;
  sim::Rng rng(h ^ 0x9E3779B97F4A7C15ull);
  for (int i = avail - 1; i > 0; --i) std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(rng.UniformInt(0, i))]);
  order.resize(static_cast<size_t>(n));
  return order;
}

// "lidar": the BEV of the receiver's sweeps merged with the senders' that hash h connects
// (current sweeps through Draco, exact poses), bit-packed.
Status CacheMerged(const perception::BevGrid& g, const FusionTrainOptions& o, uint64_t h, FusionExample& ex, CachedExample& ce) {
  std::vector<const VehicleSweeps*> sent;
  std::vector<Se2> poses;
  for (int s : PickSenders(h, static_cast<int>(ex.senders.size()))) {
    VehicleSweeps& v = ex.senders[static_cast<size_t>(s)];
    V2V_RETURN_IF_ERROR(DracoRoundTrip(v, o.draco_bits).status());
    sent.push_back(&v);
    poses.push_back(v.pose);
    ce.T_k_i.push_back(RelativePose(ex.receiver.pose, v.pose));
    ce.dt_s.push_back(0.0);
  }
  const std::vector<float> merged = VoxelizeMerged(g, ex.receiver, sent, poses);
  ce.bits = torch::empty({1, static_cast<int64_t>(merged.size() / 8)}, torch::kUInt8);
  PackOccupancy(merged, ce.bits[0].data_ptr<uint8_t>());
  return Status::Ok();
}

// Sender row k of z (k >= 1) as a receiver fuses it: through the codec and back.
Status CodeSender(const compression::LearnedCodec& codec, torch::Tensor& z, int64_t k) {
  const torch::Tensor row = z[k].to(torch::kFloat32).contiguous();
  compression::FeatureMap m;
  m.channels = static_cast<int>(row.size(0));
  m.height = static_cast<int>(row.size(1));
  m.width = static_cast<int>(row.size(2));
  m.data.assign(row.data_ptr<float>(), row.data_ptr<float>() + row.numel());
  V2V_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, codec.Encode(m));
  V2V_ASSIGN_OR_RETURN(const compression::FeatureMap d, codec.Decode(bytes.data(), bytes.size()));
  if (d.data.size() != m.data.size()) return InternalError("the sender codec changed the map's shape");
  z[k].copy_(FromVector(d.data, {row.size(0), row.size(1), row.size(2)}));
  return Status::Ok();
}

// The fusion stages: every vehicle's own BEV, as z of the frozen backbone or ("joint") as
// bit-packed occupancy; row 0 is the receiver. With a sender codec, the senders that hash h
// picks (share o.sender_codec_share) carry its decoded z instead.
Status CachePerVehicle(const perception::BevGrid& g, const FusionTrainOptions& o, const FusionExample& ex,
                       perception::LidarBackbone& backbone, const compression::LearnedCodec* codec, uint64_t h,
                       CachedExample& ce) {
  torch::Tensor bev = torch::empty({static_cast<int64_t>(1 + ex.senders.size()), g.Channels(), g.Rows(), g.Cols()});
  auto put = [&](int64_t k, const VehicleSweeps& v) {
    const std::vector<float> b = VoxelizeOwn(g, v);
    std::memcpy(bev[k].data_ptr<float>(), b.data(), b.size() * sizeof(float));
  };
  put(0, ex.receiver);
  for (size_t i = 0; i < ex.senders.size(); ++i) {
    put(static_cast<int64_t>(i) + 1, ex.senders[i]);
    ce.T_k_i.push_back(RelativePose(ex.receiver.pose, ex.senders[i].pose));
    ce.dt_s.push_back(ex.delay_s[i]);
  }
  if (o.stage == "joint") {
    ce.bits = torch::empty({bev.size(0), bev[0].numel() / 8}, torch::kUInt8);
    for (int64_t k = 0; k < bev.size(0); ++k) {
      const float* p = bev[k].data_ptr<float>();
      PackOccupancy(std::vector<float>(p, p + bev[k].numel()), ce.bits[k].data_ptr<uint8_t>());
    }
  } else {
    ce.z = backbone->forward(bev).to(torch::kFloat16).contiguous();
    for (int64_t k = 1; codec && k < ce.z.size(0); ++k)
      if (sim::ToUnit(sim::HashSeed(h, {static_cast<uint64_t>(k)})) < o.sender_codec_share)
        V2V_RETURN_IF_ERROR(CodeSender(*codec, ce.z, k));
  }
  return Status::Ok();
}

// Example e of the cache: snippet, frame and receiver from hashing (seed, e).
StatusOr<std::vector<CachedExample>> BuildCache(const sim::SimConfig& c, const perception::BevGrid& g,
                                                const FusionTrainOptions& o, perception::LidarBackbone& backbone,
                                                const compression::LearnedCodec* codec,
                                                const std::function<void(const FusionTrainProgress&)>& progress) {
  std::vector<CachedExample> cache;
  const sim::SplitRange& r = c.dataset.train;
  std::unique_ptr<sim::Scene> scene;
  std::unique_ptr<sim::RayCaster> caster;
  uint64_t scene_seed = 0;
  const int fps = std::max(1, o.frames_per_snippet);
  const int frames = std::max(1, (c.NumFrames() - c.dataset.first_frame) / c.dataset.frame_stride);
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard ng;
  for (int e = 0; e < o.cache_examples; ++e) {
    const int slot = e / fps, j = e % fps;
    const uint64_t h = sim::HashSeed(o.seed, {0x5A, static_cast<uint64_t>(slot)});
    const uint64_t seed = r.first_seed + h % static_cast<uint64_t>(std::max(1, r.count));
    if (!scene || scene_seed != seed) {
      caster.reset();
      scene = std::make_unique<sim::Scene>(sim::GenerateScene(c, seed));
      caster = std::make_unique<sim::RayCaster>(*scene);
      scene_seed = seed;
    }
    const int frame = c.dataset.first_frame +
                      static_cast<int>((static_cast<uint64_t>(j) * 7 + (h >> 8) % static_cast<uint64_t>(frames)) %
                                       static_cast<uint64_t>(frames)) * c.dataset.frame_stride;
    const std::vector<int> sdvs = sim::SelectSdvs(*scene, frame, 1.0, o.max_senders);
    const uint64_t pick = sim::HashSeed(o.seed, {0xAB, static_cast<uint64_t>(e)});
    const int receiver = sdvs[pick % sdvs.size()];
    std::vector<int> senders;
    std::vector<double> delays;
    for (int s : sdvs) {
      if (s == receiver) continue;
      senders.push_back(s);
      const double u = sim::ToUnit(sim::HashSeed(o.seed, {0xDE, static_cast<uint64_t>(e), static_cast<uint64_t>(s)}));
      delays.push_back(o.stage == "delay" ? u * o.max_delay_s : 0.0);
    }
    FusionExample ex = BuildFusionExample(g, *scene, *caster, receiver, frame, senders, delays, o.threads);
    CachedExample ce;
    if (o.stage == "lidar") {
      V2V_RETURN_IF_ERROR(CacheMerged(g, o, sim::HashSeed(o.seed, {0x11D, static_cast<uint64_t>(e)}), ex, ce));
    } else {
      V2V_RETURN_IF_ERROR(
          CachePerVehicle(g, o, ex, backbone, codec, sim::HashSeed(o.seed, {0xC0DEC, static_cast<uint64_t>(e)}), ce));
    }
    const perception::CellTargets t = perception::MakeTargets(g, ex.objects);
    ce.cls = FromVector(t.cls, {1, 1, g.OutRows(), g.OutCols()});
    ce.box = FromVector(t.box, {1, perception::kBoxValues, g.OutRows(), g.OutCols()});
    ce.fcst = FromVector(t.forecast, {1, perception::kForecastValues, g.OutRows(), g.OutCols()});
    cache.push_back(std::move(ce));
    if (progress) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      progress({"cache", e + 1, o.cache_examples, 0, (e + 1) / std::max(el, 1e-9), el});
    }
  }
  return cache;
}

}  // namespace

StatusOr<FusionTrainResult> TrainFusion(const sim::SimConfig& c, const perception::BevGrid& g, const FusionTrainOptions& o,
                                        const std::function<void(const FusionTrainProgress&)>& progress) {
  if (o.stage != "v2vnet" && o.stage != "joint" && o.stage != "delay" && o.stage != "lidar")
    return InvalidArgumentError("unknown fusion stage " + o.stage);
  const bool lidar = o.stage == "lidar";
  if ((o.stage == "joint" || o.stage == "delay") && o.init.empty())
    return InvalidArgumentError("the " + o.stage + " stage needs --init (a V2VNet model.pt)");
  if (lidar && !o.init.empty()) return InvalidArgumentError("the lidar stage starts from --backbone (a single-vehicle model.pt), not --init");
  if (o.draco_bits < 1 || o.draco_bits > 30) return InvalidArgumentError("Draco bits must be in 1..30");
  if (g.Channels() * g.Rows() * g.Cols() % 8 != 0) return InvalidArgumentError("BEV grid size must be a multiple of 8 voxels");
  if (o.cache_examples < 1 || o.batch < 1 || o.steps < 1) return InvalidArgumentError("cache examples, batch and steps must be >= 1");
  std::unique_ptr<compression::LearnedCodec> sender_codec;
  if (!o.sender_codec.empty()) {
    if (o.stage != "v2vnet" && o.stage != "delay")
      return InvalidArgumentError("--sender-codec applies to the v2vnet and delay stages (their cache holds z)");
    if (o.sender_codec_share < 0 || o.sender_codec_share > 1) return InvalidArgumentError("the sender codec share must be in [0, 1]");
    if (o.sender_codec_budget < 0 || static_cast<size_t>(o.sender_codec_budget) > compression::kMaxLearnedByteBudget)
      return InvalidArgumentError("the sender codec budget must be in 0..65535 bytes");
    V2V_ASSIGN_OR_RETURN(sender_codec, compression::LoadLearnedCodec(ResolveModelPath(o.sender_codec)));
    if (sender_codec->shape().z_channels != o.z_channels)
      return InvalidArgumentError("the sender codec " + o.sender_codec + " does not match z channels");
    sender_codec->SetByteBudget(static_cast<size_t>(o.sender_codec_budget));
  }
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return IoError("cannot create " + o.out_dir + ": " + ec.message());
  at::set_num_threads(o.threads);
  torch::manual_seed(o.seed);
  V2V_ASSIGN_OR_RETURN(perception::PnpNet single, perception::LoadPnpNet(o.backbone_weights, g, o.z_channels));
  for (auto& p : single->parameters()) p.set_requires_grad(false);

  V2VNetConfig vc;
  vc.z_channels = o.z_channels;
  vc.rounds = o.rounds;
  vc.state_extra = o.state_extra;
  vc.message_channels = o.message_channels;
  vc.full_graph = o.full_graph;
  vc.sender_geometry = o.sender_geometry;
  const fs::path ckpt = fs::path(o.out_dir) / "checkpoint.pt";
  const bool resuming = o.resume && fs::exists(ckpt);
  FusedPnp init{nullptr};
  if (!o.init.empty()) {
    V2V_ASSIGN_OR_RETURN(init, LoadFusedPnp(o.init, g));
    // The delay and joint stages continue the given model as it is; the v2vnet stage may add
    // the sender geometry to a model trained without it (its zero-initialised parts), and
    // continues a joint model with that model's backbone frozen.
    if (o.stage != "v2vnet" || init->backbone) vc = init->v2vnet->config;
    // The rounds share their weights, so the v2vnet stage may continue with another count.
    if (o.stage == "v2vnet") vc.rounds = o.rounds;
  }
  // The lidar stage trains a FusedPnp's backbone and output network only (its V2VNet part is
  // never run) and ships them in the single-vehicle format.
  const bool own_backbone = o.stage == "joint" || lidar || (init && init->backbone);
  FusedPnp model(vc, g, own_backbone);
  if (lidar && !resuming) {
    CopyWeights(*single->backbone, *model->backbone);
    CopyWeights(*single->head, *model->head);
  }
  if (init && !resuming) {
    torch::NoGradGuard ng;
    auto dst = model->named_parameters(true);
    for (auto& p : init->named_parameters(true)) {
      if (!dst.contains(p.key()) || !dst[p.key()].sizes().equals(p.value().sizes()))
        return InvalidArgumentError("--init was trained with another V2VNet config (" + p.key() + ")");
      dst[p.key()].copy_(p.value());
    }
    if (o.stage == "delay" && dst.size() != init->named_parameters(true).size())
      return InvalidArgumentError("--init was trained with another V2VNet config");
    auto srcb = init->named_buffers(true);
    for (auto& b : model->named_buffers(true))
      if (b.key() != "config" && srcb.contains(b.key())) b.value().copy_(srcb[b.key()]);
    if (o.stage == "joint" && !init->backbone) {
      // The joint fine-tune starts from the single-vehicle backbone the init was trained on.
      CopyWeights(*single->backbone, *model->backbone);
    }
  } else if (o.stage == "v2vnet" && !resuming) {
    // The output network starts from the single-vehicle one.
    CopyWeights(*single->head, *model->head);
  }
  std::vector<torch::optim::OptimizerParamGroup> groups;
  if (lidar) {
    for (auto& p : model->v2vnet->parameters()) p.set_requires_grad(false);
    groups.emplace_back(model->head->parameters(), std::make_unique<torch::optim::AdamOptions>(o.lr * o.head_lr_scale));
    groups.emplace_back(model->backbone->parameters(), std::make_unique<torch::optim::AdamOptions>(o.lr * o.backbone_lr_scale));
  } else if (o.stage != "delay") {
    groups.emplace_back(model->v2vnet->parameters(), std::make_unique<torch::optim::AdamOptions>(o.lr));
    groups.emplace_back(model->head->parameters(), std::make_unique<torch::optim::AdamOptions>(o.lr * o.head_lr_scale));
    if (o.stage == "joint")
      groups.emplace_back(model->backbone->parameters(), std::make_unique<torch::optim::AdamOptions>(o.lr * o.backbone_lr_scale));
    else if (model->backbone)
      for (auto& p : model->backbone->parameters()) p.set_requires_grad(false);
  } else {
    for (auto& p : model->parameters()) p.set_requires_grad(false);
    for (auto& p : model->v2vnet->delay->parameters()) p.set_requires_grad(true);
    groups.emplace_back(model->v2vnet->delay->parameters(), std::make_unique<torch::optim::AdamOptions>(o.lr));
  }
  torch::optim::Adam opt(groups, torch::optim::AdamOptions(o.lr));
  const perception::TrainingLoopOptions lo = perception::LoopOptionsOf(o, opt);
  // Optionally the shipped weights are a moving average of the trained ones; it lives in the
  // checkpoint, so a resumed run continues it exactly.
  std::unique_ptr<perception::WeightAverage> ema_weights;
  if (o.weight_ema > 0) ema_weights = std::make_unique<perception::WeightAverage>(*model, o.weight_ema);
  perception::ArchiveWriter write_ema;
  perception::ArchiveReader read_ema;
  if (ema_weights) {
    write_ema = [&](torch::serialize::OutputArchive& a) { ema_weights->Write(a); };
    read_ema = [&](torch::serialize::InputArchive& a) { ema_weights->Read(a); };
  }
  int resumed_step = 0;
  if (resuming) {
    V2V_ASSIGN_OR_RETURN(resumed_step, perception::LoadCheckpoint(*model, opt, ckpt.string(), read_ema));
  }
  FusionTrainResult r;
  const auto tc = std::chrono::steady_clock::now();
  // Batch norm of the backbone keeps its statistics (batches of 4 examples are too small to
  // re-estimate them); its weights train in the joint stage.
  if (model->backbone) model->backbone->eval();
  V2V_ASSIGN_OR_RETURN(std::vector<CachedExample> cache,
                       BuildCache(c, g, o, V2VNetBackbone(model, single), sender_codec.get(), progress));
  r.cache_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count();
  r.cache_examples = static_cast<int>(cache.size());
  for (const CachedExample& e : cache) r.mean_senders += static_cast<double>(e.T_k_i.size()) / static_cast<double>(cache.size());

  model->train();
  if (o.stage == "delay") {
    model->head->eval();  // frozen: keep its batch-norm statistics
  }
  if (model->backbone) model->backbone->eval();
  auto one_step = [&](int step, double scale) -> StatusOr<perception::TrainingStep> {
    // Pick every example's senders first: the joint stage runs the backbone over all the
    // picked vehicles before the fusion.
    struct Pick {
      const CachedExample* e;
      std::vector<int> senders;
    };
    std::vector<Pick> picks;
    for (int b = 0; b < o.batch; ++b) {
      const uint64_t h = sim::HashSeed(o.seed, {0xE1, static_cast<uint64_t>(step), static_cast<uint64_t>(b)});
      const CachedExample& e = cache[h % cache.size()];
      // The lidar stage's senders are merged into the cached BEV already.
      picks.push_back({&e, lidar ? std::vector<int>{} : PickSenders(h, static_cast<int>(e.T_k_i.size()))});
    }
    torch::Tensor z_all;  // joint: every picked vehicle's z, examples in order, receiver first
    if (o.stage == "joint") {
      // One vehicle at a time: every buffer stays under glibc's mmap threshold, so the heap
      // reuses them across steps (one 16-vehicle batch spent ~40 % of a step in page faults).
      std::vector<torch::Tensor> z_rows;
      for (const Pick& p : picks) {
        z_rows.push_back(model->backbone->forward(UnpackOccupancy(g, p.e->bits[0].unsqueeze(0))));
        for (int s : p.senders) z_rows.push_back(model->backbone->forward(UnpackOccupancy(g, p.e->bits[s + 1].unsqueeze(0))));
      }
      z_all = torch::cat(z_rows, 0);
    }
    std::vector<torch::Tensor> fused, cls, box, fcst;
    int64_t row = 0;
    for (const Pick& p : picks) {
      const CachedExample& e = *p.e;
      if (lidar) {
        fused.push_back(model->backbone->forward(UnpackOccupancy(g, e.bits)));
        cls.push_back(e.cls);
        box.push_back(e.box);
        fcst.push_back(e.fcst);
        continue;
      }
      auto z_of = [&](int k) {  // k: 0 receiver, s + 1 sender s
        return o.stage == "joint" ? z_all[row++].unsqueeze(0) : e.z[k].unsqueeze(0).to(torch::kFloat32);
      };
      const torch::Tensor z_k = z_of(0);
      std::vector<SenderInput> senders;
      for (int s : p.senders) senders.push_back({z_of(s + 1), e.dt_s[static_cast<size_t>(s)], e.T_k_i[static_cast<size_t>(s)]});
      fused.push_back(model->v2vnet->forward(z_k, senders));
      cls.push_back(e.cls);
      box.push_back(e.box);
      fcst.push_back(e.fcst);
    }
    const perception::HeadOutput out = model->head->forward(torch::cat(fused, 0));
    const perception::LossTerms l = perception::PnpLoss(out, torch::cat(cls, 0), torch::cat(box, 0), torch::cat(fcst, 0), o.box_beta,
                                                        o.iou_aware_score ? g.OutCell() : 0.0);
    opt.zero_grad();
    l.total.backward();
    torch::nn::utils::clip_grad_norm_(model->parameters(), 10.0);
    opt.step();
    if (ema_weights) ema_weights->Update(*model, step + 1);
    return perception::TrainingStep{l.total.item<double>(), {{"cls", l.cls.item<double>()}, {"box", l.box.item<double>()},
                                                             {"forecast", l.forecast.item<double>()}, {"lr_scale", scale}}};
  };
  V2V_ASSIGN_OR_RETURN(
      const perception::TrainingLoopResult loop,
      perception::RunTrainingLoop(
          lo, opt, resumed_step, one_step,
          [&](const perception::TrainingTick& t) {
            if (progress) progress({"train", t.step, t.total, t.loss_ema, t.samples_per_s, t.elapsed_s});
          },
          [&](int at) { return perception::SaveCheckpoint(*model, opt, at, ckpt.string(), write_ema); }));
  V2V_RETURN_IF_ERROR(perception::SaveCheckpoint(*model, opt, loop.steps_done, ckpt.string(), write_ema));
  // The single-vehicle format of the model's backbone and output network: the lidar stage's
  // model; for a joint model the codec stage's --backbone (its z) for a codec matched to it.
  auto save_single = [&](const std::string& name) {
    perception::PnpNet as_single(perception::NetConfig{g.Channels(), vc.z_channels});
    CopyWeights(*model->backbone, *as_single->backbone);
    CopyWeights(*model->head, *as_single->head);
    return perception::SavePnpNet(as_single, g, (fs::path(o.out_dir) / name).string());
  };
  if (ema_weights) {
    // model_last.pt keeps the last weights for comparison; model.pt (and backbone.pt) ship the average.
    V2V_RETURN_IF_ERROR(lidar ? save_single("model_last.pt") : SaveFusedPnp(model, (fs::path(o.out_dir) / "model_last.pt").string()));
    ema_weights->CopyTo(*model);
  }
  if (lidar) {
    V2V_RETURN_IF_ERROR(save_single("model.pt"));
  } else {
    V2V_RETURN_IF_ERROR(SaveFusedPnp(model, (fs::path(o.out_dir) / "model.pt").string()));
    if (model->backbone) V2V_RETURN_IF_ERROR(save_single("backbone.pt"));
  }
  r.steps_done = loop.steps_done;
  r.finished = loop.finished;
  r.final_loss = loop.loss_ema;
  r.seconds = loop.seconds;
  return r;
}

}  // namespace v2v::aggregation
