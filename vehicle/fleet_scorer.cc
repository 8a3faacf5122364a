#include "vehicle/fleet_scorer.h"

#include <limits>

#include "sim/labels.h"
#include "aggregation/method.h"

namespace v2v::vehicle {

StatusOr<std::unique_ptr<FleetScorer>> FleetScorer::Create(const ScorerOptions& o) {
  std::unique_ptr<FleetScorer> s(new FleetScorer());
  s->o_ = o;
  V2V_ASSIGN_OR_RETURN(s->transport_, runtime::CreateTransport(o.vendor, o.transport));
  runtime::QosProfile q = runtime::SensorStreamQos();
  q.history_depth = 256;  // every vehicle's frame of a sweep, with room to spare
  q.max_samples = 1024;
  if (o.transport.security.enabled()) q.partition = runtime::kAnyVehiclePartition;
  const std::string topic = std::string(runtime::DefaultTopicName(runtime::TopicKind::kDetectionFrame)) + o.topic_suffix;
  V2V_ASSIGN_OR_RETURN(s->reader_, s->transport_->CreateReader(runtime::TopicKind::kDetectionFrame, topic, q));
  s->thread_ = std::thread([p = s.get()] { p->Loop(); });
  return s;
}

FleetScorer::~FleetScorer() { Stop(); }

void FleetScorer::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void FleetScorer::Loop() {
  runtime::ValidationLimits limits;
  limits.known_senders = std::set<uint32_t>(o_.fleet.begin(), o_.fleet.end());
  // The scorer has no sim clock of its own: time bounds are the nodes' business.
  limits.max_age_ns = std::numeric_limits<int64_t>::max() / 4;
  limits.max_future_ns = std::numeric_limits<int64_t>::max() / 4;
  std::vector<runtime::Received> got;
  bool last = false;
  while (true) {
    if (stop_.load()) last = true;  // one more pass drains what is queued
    reader_->WaitForData(last ? 0 : 50'000'000);
    while (true) {
      got.clear();
      auto n = reader_->Take(&got, 64);
      if (!n.ok() || *n == 0) break;
      std::lock_guard<std::mutex> lock(mu_);
      for (runtime::Received& r : got) {
        auto* d = std::get_if<runtime::DetectionFrame>(&r.message);
        if (!d) continue;
        runtime::RejectReason why = runtime::ValidateDetectionFrame(*d, limits, d->header.sweep_start_ns);
        if (!runtime::WriterMayClaim(r.info.writer_partition, d->header.sender_id, o_.transport.security.enabled()))
          why = runtime::RejectReason::kIdentityMismatch;
        rejected_.Add(why);
        if (why != runtime::RejectReason::kNone) continue;
        frames_.emplace(FrameKey{d->header.sender_id, d->header.seq}, std::move(*d));
      }
    }
    if (last) break;
  }
}

std::map<FrameKey, runtime::DetectionFrame> FleetScorer::Frames() const {
  std::lock_guard<std::mutex> lock(mu_);
  return frames_;
}

runtime::RejectCounters FleetScorer::Rejected() const {
  std::lock_guard<std::mutex> lock(mu_);
  return rejected_;
}

FleetScore ScoreFleet(const sim::Scene& scene, const std::vector<uint32_t>& sdvs, int first_frame, int num_frames,
                      const std::map<FrameKey, runtime::DetectionFrame>& frames) {
  const std::vector<int> sdv_ids(sdvs.begin(), sdvs.end());
  FleetScore score;
  std::vector<perception::EvalFrame> all;
  std::map<uint32_t, std::vector<perception::EvalFrame>> per;
  for (uint32_t v : sdvs) {
    for (int k = first_frame; k < first_frame + num_frames; ++k) {
      auto it = frames.find({v, static_cast<uint64_t>(k)});
      if (it == frames.end()) {
        ++score.frames_missing;
        continue;
      }
      const sim::FrameLabels labels = sim::LabelFrame(scene, k, static_cast<int>(v), sdv_ids);
      std::vector<perception::GroundTruthObject> scored;
      std::vector<RotatedBox> ignored{labels.ego_box};  // the receiver itself and the other SDVs
      for (const sim::ObjectLabel& o : labels.objects) {
        if (o.is_sdv) ignored.push_back(o.box);
        else scored.push_back({o.box, o.future});
      }
      std::vector<perception::ScoredDetection> dets;
      for (const runtime::Detection& d : it->second.detections) dets.push_back(aggregation::FromWire(d));
      perception::EvalFrame f = perception::MakeEvalFrame(std::to_string(v) + "/" + std::to_string(k), std::move(scored), ignored, dets);
      per[v].push_back(f);
      all.push_back(std::move(f));
      ++score.frames_scored;
    }
  }
  score.all = perception::Evaluate(all);
  for (auto& [v, fs] : per) score.per_vehicle[v] = perception::Evaluate(fs);
  score.frames = std::move(all);
  return score;
}

StatusOr<std::vector<perception::PairedDifference>> PairedFleetDifferences(const FleetScore& run, const FleetScore& reference,
                                                                            const perception::BootstrapOptions& options,
                                                                            int* common_frames) {
  std::map<std::string, const perception::EvalFrame*> ref;
  for (const perception::EvalFrame& f : reference.frames) ref[f.id] = &f;
  std::vector<perception::EvalFrame> a, b;
  for (const perception::EvalFrame& f : run.frames) {
    auto it = ref.find(f.id);
    if (it == ref.end()) continue;
    a.push_back(f);
    b.push_back(*it->second);
  }
  if (common_frames) *common_frames = static_cast<int>(a.size());
  if (a.empty()) return InvalidArgumentError("the two runs scored no (vehicle, frame) in common");
  return perception::PairedBootstrap({{"run", &a}, {"reference", &b}}, {{"run", "reference"}}, options);
}

}  // namespace v2v::vehicle
