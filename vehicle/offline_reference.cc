#include "vehicle/offline_reference.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "aggregation/fused_pnp.h"
#include "aggregation/train/fusion_example.h"
#include "compression/feature_codec.h"
#include "compression/learned/learned_codec.h"
#include "core/crc32c.h"
#include "perception/targets.h"
#include "sim/labels.h"
#include "sim/lidar.h"

namespace v2v::vehicle {
namespace {

// As the pipeline publishes them: the vehicle whose footprint is `own` leaves itself out.
std::vector<perception::ScoredDetection> Detect(const perception::BevGrid& g, perception::OutputNetwork& head,
                                                const torch::Tensor& z, const RotatedBox& own) {
  perception::DecodeOptions d;
  d.own_footprint = own;
  return perception::DetectOnZ(g, head, z, d);
}

}  // namespace

StatusOr<std::map<FrameKey, ReferenceFrame>> OfflineReference(const PipelineOptions& o, const sim::Scene& scene,
                                                              const perception::BevGrid& g,
                                                              const std::vector<uint32_t>& sdvs_in, int first_frame,
                                                              int num_frames) {
  if (o.method != FleetMethod::kNoFusion && o.method != FleetMethod::kV2VNet && o.method != FleetMethod::kV2VNetCodec)
    return InvalidArgumentError(std::string("offline reference: method ") + FleetMethodName(o.method) +
                                " is not supported (nofusion, v2vnet, v2vnet+codec)");
  std::vector<int> sdvs(sdvs_in.begin(), sdvs_in.end());
  std::sort(sdvs.begin(), sdvs.end());  // the fusion window hands senders over in id order
  for (int k = first_frame; k < first_frame + num_frames; ++k)
    for (int v : sdvs)
      if (scene.SweepStart(v, k) != scene.FrameTime(k))
        return FailedPreconditionError("offline reference: SDV " + std::to_string(v) +
                                       " has a trigger offset; run with sim.max_trigger_offset_s = 0");
  at::set_num_threads(o.threads);
  torch::NoGradGuard no_grad;
  V2V_ASSIGN_OR_RETURN(perception::PnpNet single, perception::LoadPnpNet(o.backbone_weights, g, o.z_channels));
  aggregation::FusedPnp fused{nullptr};
  std::unique_ptr<compression::LearnedCodec> codec;
  if (o.method != FleetMethod::kNoFusion) {
    V2V_ASSIGN_OR_RETURN(fused, aggregation::LoadFusedPnp(o.fusion_weights, g));
  }
  if (o.method == FleetMethod::kV2VNetCodec) {
    V2V_ASSIGN_OR_RETURN(codec, compression::LoadLearnedCodec(o.codec_weights));
  }
  const sim::RayCaster caster(scene);
  std::map<FrameKey, ReferenceFrame> out;
  for (int k = first_frame; k < first_frame + num_frames; ++k) {
    // Every vehicle's example (itself receiving from all others, no delay).
    std::vector<torch::Tensor> z(sdvs.size()), z_hat(sdvs.size());
    std::vector<Se2> pose(sdvs.size());
    for (size_t i = 0; i < sdvs.size(); ++i) {
      const aggregation::FusionExample ex = aggregation::BuildFusionExample(g, scene, caster, sdvs[i], k, {}, {}, o.threads);
      const std::vector<float> bev = aggregation::VoxelizeOwn(g, ex.receiver);
      // As the pipeline: V2VNet vehicles' z from the V2VNet model's backbone (fused_pnp.h).
      z[i] = aggregation::V2VNetBackbone(fused, single)
                 ->forward(torch::from_blob(const_cast<float*>(bev.data()), {1, g.Channels(), g.Rows(), g.Cols()}))
                 .contiguous();
      pose[i] = ex.receiver.pose;
      ReferenceFrame& r = out[{static_cast<uint32_t>(sdvs[i]), static_cast<uint64_t>(k)}];
      if (o.method == FleetMethod::kNoFusion) continue;
      std::vector<uint8_t> bytes;
      if (o.method == FleetMethod::kV2VNet) {
        bytes.resize(static_cast<size_t>(z[i].numel()) * sizeof(float));
        std::memcpy(bytes.data(), z[i].data_ptr<float>(), bytes.size());
        z_hat[i] = z[i];
      } else {
        compression::FeatureMap map{static_cast<int>(z[i].size(1)), static_cast<int>(z[i].size(2)), static_cast<int>(z[i].size(3)),
                                    std::vector<float>(z[i].data_ptr<float>(), z[i].data_ptr<float>() + z[i].numel())};
        V2V_ASSIGN_OR_RETURN(bytes, codec->Encode(map));
        V2V_ASSIGN_OR_RETURN(compression::FeatureMap back, codec->Decode(bytes.data(), bytes.size()));
        z_hat[i] = torch::from_blob(back.data.data(), z[i].sizes()).clone();
      }
      r.crc32c = Crc32c(bytes.data(), bytes.size());
      r.bytes = bytes.size();
    }
    for (size_t i = 0; i < sdvs.size(); ++i) {
      ReferenceFrame& r = out[{static_cast<uint32_t>(sdvs[i]), static_cast<uint64_t>(k)}];
      if (o.method == FleetMethod::kNoFusion) {
        r.detections = Detect(g, single->head, z[i], sim::OwnFootprint(scene, sdvs[i]));
        continue;
      }
      std::vector<aggregation::SenderInput> in;
      for (size_t j = 0; j < sdvs.size(); ++j)
        if (j != i) in.push_back({z_hat[j], 0.0, aggregation::RelativePose(pose[i], pose[j])});
      r.detections = Detect(g, fused->head, fused->v2vnet->forward(z[i], in), sim::OwnFootprint(scene, sdvs[i]));
    }
  }
  return out;
}

ConsistencyReport CompareWithReference(const std::map<FrameKey, ReferenceFrame>& reference,
                                       const std::map<FrameKey, runtime::DetectionFrame>& fleet,
                                       const std::map<FrameKey, std::pair<uint32_t, size_t>>& sent) {
  ConsistencyReport c;
  for (const auto& [key, ref] : reference) {
    auto it = fleet.find(key);
    if (it == fleet.end()) {
      ++c.frames_missing;
      continue;
    }
    ++c.frames_compared;
    auto s = sent.find(key);
    if (ref.bytes > 0 && (s == sent.end() || s->second.first != ref.crc32c || s->second.second != ref.bytes))
      ++c.bitstream_mismatches;
    const auto& dets = it->second.detections;
    if (dets.size() != ref.detections.size()) {
      ++c.count_mismatches;
      continue;
    }
    for (size_t d = 0; d < dets.size(); ++d) {
      const perception::ScoredDetection a = FromWire(dets[d]);
      const perception::ScoredDetection& b = ref.detections[d];
      double e = (a.box.center - b.box.center).norm();
      e = std::max({e, std::abs(a.box.length - b.box.length), std::abs(a.box.width - b.box.width)});
      for (int w = 0; w < kNumWaypoints; ++w)
        e = std::max(e, (a.forecast.waypoints[static_cast<size_t>(w)] - b.forecast.waypoints[static_cast<size_t>(w)]).norm());
      c.max_position_error_m = std::max(c.max_position_error_m, e);
      c.max_score_error = std::max(c.max_score_error, std::abs(a.score - b.score));
    }
  }
  return c;
}

}  // namespace v2v::vehicle
