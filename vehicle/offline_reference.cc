#include "vehicle/offline_reference.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>

#include "aggregation/fusion_method.h"
#include "aggregation/train/fusion_example.h"
#include "core/crc32c.h"
#include "runtime/pose6.h"
#include "sim/labels.h"
#include "sim/lidar.h"

namespace v2v::vehicle {
namespace {

// The pose a node puts in its headers and fuses at: the vehicle's track at the sweep start.
Se2 TrackPose(const sim::Scene& scene, int actor, int frame) {
  return scene.actors.at(static_cast<size_t>(actor)).track.PoseAt(scene.FrameTime(frame));
}

}  // namespace

StatusOr<std::map<FrameKey, ReferenceFrame>> OfflineReference(const PipelineOptions& o, const sim::Scene& scene,
                                                              const perception::BevGrid& g,
                                                              const std::vector<uint32_t>& sdvs_in, int first_frame,
                                                              int num_frames) {
  std::vector<int> sdvs(sdvs_in.begin(), sdvs_in.end());
  std::sort(sdvs.begin(), sdvs.end());  // the fusion window hands senders over in id order
  for (int k = first_frame; k < first_frame + num_frames; ++k)
    for (int v : sdvs)
      if (scene.SweepStart(v, k) != scene.FrameTime(k))
        return FailedPreconditionError("offline reference: SDV " + std::to_string(v) +
                                       " has a trigger offset; run with sim.max_trigger_offset_s = 0");
  at::set_num_threads(o.threads);
  V2V_ASSIGN_OR_RETURN(std::shared_ptr<aggregation::MethodModels> models, aggregation::MethodModels::Load(o, g, {o.method}));
  const int64_t period_ns = scene.config.FramePeriodNs();
  // One receiver per vehicle for the whole run: LiDAR senders' earlier sweeps are kept, as a node keeps them.
  std::vector<aggregation::Receiver> receivers;
  for (size_t i = 0; i < sdvs.size(); ++i) receivers.emplace_back(o.method, models, period_ns);
  const sim::RayCaster caster(scene);
  std::map<FrameKey, ReferenceFrame> out;
  for (int k = first_frame; k < first_frame + num_frames; ++k) {
    // Every vehicle perceives and publishes; the ideal link delivers every message to every
    // other vehicle, with the header the node writes.
    std::vector<aggregation::Perception> self;
    std::vector<runtime::AnyMessage> sent(sdvs.size());
    std::vector<runtime::FrameHeader> headers(sdvs.size());
    std::vector<bool> sends(sdvs.size(), false);
    for (size_t i = 0; i < sdvs.size(); ++i) {
      const aggregation::FusionExample ex = aggregation::BuildFusionExample(g, scene, caster, sdvs[i], k, {}, {}, o.threads);
      self.emplace_back(models, ex.receiver, sim::OwnFootprint(scene, sdvs[i]));
      V2V_ASSIGN_OR_RETURN(runtime::OutgoingMessage msg,
                           self.back().Publish(aggregation::SendKind(o.method, scene.seed, sdvs[i], k)));
      ReferenceFrame& r = out[{static_cast<uint32_t>(sdvs[i]), static_cast<uint64_t>(k)}];
      runtime::FrameHeader& h = headers[i];
      h.sender_id = static_cast<uint32_t>(sdvs[i]);
      h.seq = static_cast<uint64_t>(k);
      h.sweep_start_ns = scene.FrameTime(k).ns();
      h.pose = runtime::ToPose6(TrackPose(scene, sdvs[i], k));
      if (const auto* f = std::get_if<runtime::FeatureFrame>(&msg)) {
        r.crc32c = Crc32c(f->bitstream.data(), f->bitstream.size());
        r.bytes = f->bitstream.size();
      } else if (const auto* l = std::get_if<runtime::LidarFrame>(&msg)) {
        r.crc32c = Crc32c(l->payload.data(), l->payload.size());
        r.bytes = l->payload.size();
      } else if (const auto* d = std::get_if<runtime::DetectionFrame>(&msg)) {
        r.bytes = d->detections.size() * sizeof(runtime::Detection);  // as the node logs it (no CRC)
      }
      sends[i] = aggregation::ToAnyMessage(std::move(msg), h, &sent[i]);
    }
    for (size_t i = 0; i < sdvs.size(); ++i) {
      std::vector<runtime::FusedFrame> in;
      for (size_t j = 0; j < sdvs.size(); ++j) {
        if (j == i || !sends[j]) continue;
        in.push_back(aggregation::InWindow(headers[j], &sent[j], TrackPose(scene, sdvs[i], k)));
      }
      const FrameKey key{static_cast<uint32_t>(sdvs[i]), static_cast<uint64_t>(k)};
      V2V_ASSIGN_OR_RETURN(out[key].detections, receivers[i].Fuse(self[i], in));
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
      const perception::ScoredDetection a = aggregation::FromWire(dets[d]);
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
