#include "runtime/node/vehicle_node.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <deque>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <queue>
#include <thread>
#include <tuple>
#include <type_traits>

#include "core/crc32c.h"
#include "core/se3.h"
#include "runtime/node/plausibility.h"
#include "runtime/node/rate_limiter.h"
#include "runtime/node/sender_bindings.h"
#include "runtime/node/sequence_claims.h"
#include "runtime/node/writer_registry.h"
#include "runtime/pose6.h"
#include "runtime/predicted_objects.h"
#include "runtime/record/node_recorder.h"
#include "runtime/sim_clock.h"

namespace v2v::runtime {
namespace {

constexpr size_t kHeaderBytes = 120;  // FeatureFrame fields around the bitstream, on the wire

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

template <typename T>
constexpr bool IsRos2Message = std::is_same_v<T, ros2::PredictedObjects> || std::is_same_v<T, ros2::PointCloud2> ||
                               std::is_same_v<T, ros2::Odometry>;

// The header of whichever message kind it is (a static dummy for kinds without one).
FrameHeader& HeaderOf(AnyMessage& m) {
  return std::visit([](auto& x) -> FrameHeader& {
    using T = std::decay_t<decltype(x)>;
    if constexpr (std::is_same_v<T, FleetControl> || IsRos2Message<T>) {
      static FrameHeader none;
      return none;
    } else {
      return x.header;
    }
  }, m);
}

// Bytes the radio carries for a message: payload plus the fixed fields around it.
size_t WireBytes(const AnyMessage& m) {
  if (const auto* f = std::get_if<FeatureFrame>(&m)) return f->bitstream.size() + kHeaderBytes;
  if (const auto* l = std::get_if<LidarFrame>(&m)) return l->payload.size() + kHeaderBytes;
  if (const auto* d = std::get_if<DetectionFrame>(&m)) return d->detections.size() * sizeof(Detection) + kHeaderBytes;
  return kHeaderBytes;
}

}  // namespace

// A sweep's publish (kind 0, at its end or, live, at its arrival) or its fusion (kind 1, at its
// deadline); run in (time, kind, frame) order.
struct NodeEvent {
  int64_t t;
  int kind;
  int frame;
  int64_t start;
  bool operator>(const NodeEvent& b) const { return std::tie(t, kind, frame) > std::tie(b.t, b.kind, b.frame); }
};

struct VehicleNode::Impl {
  NodeOptions o;
  std::priority_queue<NodeEvent, std::vector<NodeEvent>, std::greater<NodeEvent>> events;
  int live_sweeps = 0;  // a live sensor's sweeps taken so far
  Status sensor_status;
  SensorSource* sensor = nullptr;
  int64_t period_ns = 0;  // the sensor's
  std::unique_ptr<SweepProcessor> processor;
  std::unique_ptr<Transport> transport;
  std::unique_ptr<Writer> feature_writer, lidar_writer, shared_writer, detection_writer;
  std::unique_ptr<Writer> ros2_objects_writer;  // null unless NodeOptions::ros2_objects_topic
  std::unique_ptr<NodeRecorder> recorder;        // null unless NodeOptions::mcap_path
  std::unique_ptr<Reader> feature_reader, lidar_reader, shared_reader;
  std::string reader_topics[3];  // features, lidar, shared outputs: written and read by every node
  std::string detections_topic;
  std::unique_ptr<LinkModel> link;
  FusionWindow<AnyMessage> window;
  SenderRateLimiter limiter;
  bool secure = false;  // DDS Security: every frame must come from its sender's own partition
  SenderPlausibility plausibility;
  SenderBindings bindings;
  std::optional<WriterRegistry> registry;  // NodeOptions::writer_registry_dir
  size_t peers_unpinned = 0;
  int64_t next_pin_check_ns = 0;  // wall
  int64_t run_start_ns = std::numeric_limits<int64_t>::min();  // the first scheduled sweep's start (a live sensor: none)
  SequenceClaims claims;
  std::map<std::pair<uint32_t, uint64_t>, AnyMessage> pending;
  // What this node published last (seq, payload CRC, payload bytes): DDS hands a participant
  // its own samples too; in plain DDS these tell them from another writer's claims of our id.
  std::deque<std::tuple<uint64_t, uint32_t, size_t>> own_recent;
  NodeSummary summary;
  std::ofstream metrics;
  SimClock clock{0, 1.0};
  std::map<int, std::pair<uint32_t, size_t>> sent_log;  // frame -> (CRC-32C, bytes) until its metrics line
  struct {
    RejectCounters rejects;
    std::array<uint64_t, 4> link_drops{};
  } reported;  // the counters at the last metrics line

  // The end of the run's accounting (SampleAccounting), from the counters kept on the way.
  void Account() {
    SampleAccounting& a = summary.accounting;
    a.received = summary.received_samples;
    a.rejected = summary.rejects.Rejected();
    a.link_dropped = 0;
    for (uint64_t d : summary.link_drops) a.link_dropped += d;
    a.in_link_at_end = pending.size();
    a.unseen = bindings.unseen();
    const WindowCounters& w = window.counters();
    a.window_dropped = w.duplicate + w.out_of_order + w.stale;
    a.replaced = w.replaced;
    a.held_at_end = window.HeldFrames();
    a.fused = summary.fused_frames;
    a.fused_unused = 0;
    for (const auto& [why, n] : summary.fuse_rejected) a.fused_unused += n;
    for (Reader* r : {feature_reader.get(), lidar_reader.get(), shared_reader.get()}) {
      const EndpointStatus st = r->GetStatus();
      a.dds_lost += st.samples_lost;
      a.dds_rejected += st.samples_rejected;
    }
  }

  // One of this node's own recent samples, handed back by DDS. Any other sample claiming our
  // id goes on to validation, which counts it as own_message.
  bool IsOwnSample(AnyMessage& m) const {
    const FrameHeader& h = HeaderOf(m);
    if (h.sender_id != o.id) return false;
    const auto [crc, bytes] = PayloadId(m);
    for (const auto& [seq, c, b] : own_recent)
      if (seq == h.seq && c == crc && b == bytes) return true;
    return false;
  }
  static std::pair<uint32_t, size_t> PayloadId(const AnyMessage& m) {
    if (const auto* f = std::get_if<FeatureFrame>(&m)) return {f->crc32c, f->bitstream.size()};
    if (const auto* l = std::get_if<LidarFrame>(&m)) return {l->crc32c, l->payload.size()};
    if (const auto* d = std::get_if<DetectionFrame>(&m)) return {0, d->detections.size() * sizeof(Detection)};
    return {0, 0};
  }

  RejectReason Validate(const AnyMessage& m, int64_t now) const {
    if (const auto* f = std::get_if<FeatureFrame>(&m)) return ValidateFeatureFrame(*f, o.limits, now);
    if (const auto* l = std::get_if<LidarFrame>(&m)) return ValidateLidarFrame(*l, o.limits, now);
    if (const auto* d = std::get_if<DetectionFrame>(&m)) return ValidateDetectionFrame(*d, o.limits, now);
    return RejectReason::kUnknownCodec;
  }

  // At most kMaxBatches takes per call, so that a flood cannot keep the node from its
  // next event: WaitUntil checks the clock between calls.
  static constexpr int kMaxBatches = 4;
  // The rate limiter's key for a sample: the DDS writer it came from (its GUID, and
  // the reader's index: one budget per topic); the claimed sender id only where a
  // transport reports no writer.
  static uint64_t SourceKey(int reader_index, const SampleInfo& info, uint32_t sender) {
    if (info.writer_id == 0) return (uint64_t{1} << 63) | sender;
    return (info.writer_id * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(reader_index)) & ~(uint64_t{1} << 63);
  }

  void IngestFrom(Reader& reader, int reader_index) {
    std::vector<Received> got;
    for (int batch = 0; batch < kMaxBatches; ++batch) {
      got.clear();
      auto n = reader.Take(&got, 64);
      if (!n.ok() || *n == 0) break;
      const int64_t now = clock.NowNs();
      for (Received& r : got) {
        AnyMessage& m = r.message;
        const FrameHeader& h = HeaderOf(m);
        // Under DDS Security the writer's partition is its authenticated identity (see
        // runtime/transport/security.h); in plain DDS it is empty and only the header counts.
        const std::optional<uint32_t> writer = VehicleOfPartition(r.info.writer_partition);
        if (writer ? *writer == o.id : IsOwnSample(m)) {
          ++summary.accounting.own_samples;
          continue;
        }
        ++summary.received_samples;
        summary.received_bytes += WireBytes(m) - kHeaderBytes;
        if (recorder) RecordSample(false, reader_topics[reader_index], m);
        // Nothing a fleet sends exists before this node's first sweep starts (a sender publishes
        // at its sweep's end): earlier samples are forgeries that would bind ids or seed plausibility.
        RejectReason why = now < run_start_ns ? RejectReason::kBeforeStart : Validate(m, now);
        if (why == RejectReason::kNone) why = processor->Admit(m);
        // A vehicle cannot speak for another: checked first, so a spoofer cannot spend the
        // victim's rate budget or plausibility history.
        if (!WriterMayClaim(r.info.writer_partition, h.sender_id, secure)) why = RejectReason::kIdentityMismatch;
        if (why == RejectReason::kNone && bindings.Conflicts(h.sender_id, reader_index, r.info.writer_id, now))
          why = RejectReason::kIdentityConflict;
        if (why == RejectReason::kNone) {
          const Plausibility p = plausibility.Judge(h);
          if (p == Plausibility::kNonMonotonic) why = RejectReason::kNonMonotonic;
          if (p == Plausibility::kImplausibleMotion) why = RejectReason::kImplausibleMotion;
          if (p == Plausibility::kOffPeriod) why = RejectReason::kOffPeriod;
        }
        // First wins: a replay or forged copy of a taken (sender, seq) never replaces it, and
        // costs neither the link model nor the sender's rate budget; the seq is taken only
        // by a sample that is accepted.
        if (why == RejectReason::kNone) {
          const SequenceClaims::Verdict c = claims.Check(h.sender_id, h.seq);
          if (c == SequenceClaims::Verdict::kTaken || pending.count({h.sender_id, h.seq})) why = RejectReason::kDuplicate;
          if (c == SequenceClaims::Verdict::kBeyondHorizon) why = RejectReason::kTooOld;
        }
        if (why == RejectReason::kNone && !limiter.Allow(SourceKey(reader_index, r.info, h.sender_id), now))
          why = RejectReason::kRateLimited;
        if (why == RejectReason::kNone) {
          claims.Claim(h.sender_id, h.seq);
          plausibility.Accept(h);
          bindings.Accepted(h.sender_id, reader_index, r.info.writer_id, now);
        }
        bindings.Observe(h.sender_id, reader_index, r.info.writer_id, h.seq);
        summary.rejects.Add(why);
        if (why != RejectReason::kNone) continue;
        Transmission t;
        t.sender = h.sender_id;
        t.seq = h.seq;
        t.ready_ns = h.sweep_start_ns + period_ns;
        t.bytes = WireBytes(m);
        t.sender_position = Eigen::Vector2d(h.pose.x, h.pose.y);
        link->Submit(t);
        pending[{t.sender, t.seq}] = std::move(m);
      }
    }
  }

  // A recording that fails (disk full) stops; the node goes on.
  void KeepRecording(const Status& r) {
    if (r.ok() || !recorder) return;
    std::fprintf(stderr, "node %u: MCAP recording stopped: %s\n", o.id, r.message().c_str());
    summary.record_error = r.message();
    recorder.reset();
  }
  void RecordSample(bool sent, const std::string& topic, const AnyMessage& m) {
    if (recorder) KeepRecording(recorder->Sample(sent, topic, clock.NowNs(), m));
  }

  // Peers' writers from the fleet's registry, pinned as soon as their files are there (looked
  // for at most every 100 ms while some are missing).
  void PinPeers() {
    if (!registry || peers_unpinned == 0 || SimClock::WallNowNs() < next_pin_check_ns) return;
    next_pin_check_ns = SimClock::WallNowNs() + 100'000'000;
    peers_unpinned = 0;
    for (uint32_t peer : o.fleet) {
      if (peer == o.id || bindings.Pinned(peer)) continue;
      if (auto writers = registry->Lookup(peer)) {
        bindings.Pin(peer, *writers);
        ++summary.pinned_senders;
      } else {
        ++peers_unpinned;
      }
    }
  }

  void Ingest() {
    PinPeers();
    const double c0 = ThreadCpuMs();
    IngestFrom(*feature_reader, 0);
    IngestFrom(*lidar_reader, 1);
    IngestFrom(*shared_reader, 2);
    summary.cpu_ms_receive += ThreadCpuMs() - c0;
  }

  void Schedule(const SweepSlot& s, int64_t publish_at) {
    events.push({publish_at, 0, s.frame, s.start_ns});
    events.push({s.start_ns + o.window.window_ns, 1, s.frame, s.start_ns});
  }
  bool TakingLiveSweeps() const { return sensor->IsLive() && (o.max_sweeps == 0 || live_sweeps < o.max_sweeps); }

  // A live sensor's new sweeps join the events, published now (they have ended).
  void PollSensor() {
    if (!TakingLiveSweeps() || !sensor_status.ok()) return;
    StatusOr<std::vector<SweepSlot>> fresh = sensor->Poll();
    if (!fresh.ok()) {
      sensor_status = fresh.status();
      return;
    }
    for (const SweepSlot& s : *fresh) {
      if (!TakingLiveSweeps()) break;
      Schedule(s, clock.NowNs());
      ++live_sweeps;
    }
  }

  // Receives (and polls a live sensor) until the first event is due; returns at once when there
  // is none and none can come, or on stop.
  void WaitForNextEvent(const std::atomic<bool>& stop) {
    while (!stop.load() && sensor_status.ok()) {
      PollSensor();
      if (events.empty() && !TakingLiveSweeps()) break;
      const int64_t wall_left = events.empty() ? 5'000'000 : clock.WallFromSim(events.top().t) - SimClock::WallNowNs();
      if (wall_left <= 0) break;
      feature_reader->WaitForData(std::min<int64_t>(wall_left, 5'000'000));
      Ingest();
    }
    Ingest();
  }

  Status Publish(int frame, int64_t start_ns) {
    const double c0 = ThreadCpuMs();
    StatusOr<OutgoingMessage> produced = processor->Produce(frame, start_ns);
    if (!produced.ok()) return produced.status();
    OutgoingMessage& out = *produced;
    FrameHeader h;
    h.sender_id = o.id;
    h.seq = static_cast<uint64_t>(frame);
    h.sweep_start_ns = start_ns;
    h.pose = ToPose6(sensor->EgoPose(start_ns));
    uint32_t last_crc = 0;
    size_t last_sent_bytes = 0;
    if (auto* f = std::get_if<FeatureFrame>(&out)) {
      f->header = h;
      f->crc32c = last_crc = Crc32c(f->bitstream.data(), f->bitstream.size());
      last_sent_bytes = f->bitstream.size();
      V2V_RETURN_IF_ERROR(feature_writer->Publish(*f));
      if (recorder) RecordSample(true, reader_topics[0], *f);
    } else if (auto* l = std::get_if<LidarFrame>(&out)) {
      l->header = h;
      l->crc32c = last_crc = Crc32c(l->payload.data(), l->payload.size());
      last_sent_bytes = l->payload.size();
      V2V_RETURN_IF_ERROR(lidar_writer->Publish(*l));
      if (recorder) RecordSample(true, reader_topics[1], *l);
    } else if (auto* d = std::get_if<DetectionFrame>(&out)) {
      d->header = h;
      last_sent_bytes = d->detections.size() * sizeof(Detection);
      V2V_RETURN_IF_ERROR(shared_writer->Publish(*d));
      if (recorder) RecordSample(true, reader_topics[2], *d);
    }
    sent_log[frame] = {last_crc, last_sent_bytes};
    if (out.index() != 0) {
      own_recent.emplace_back(h.seq, last_crc, last_sent_bytes);
      if (own_recent.size() > 16) own_recent.pop_front();
      ++summary.sent_frames;
      summary.sent_bytes += last_sent_bytes;
    }
    summary.cpu_ms_publish += ThreadCpuMs() - c0;
    return Status::Ok();
  }

  Status Deadline(int frame, int64_t start_ns, int64_t lateness_ns) {
    const double c0 = ThreadCpuMs();
    const int64_t deadline = start_ns + o.window.window_ns;
    const Se2 receiver_pose = sensor->EgoPose(start_ns);
    link->SetReceiverPosition(receiver_pose.translation());
    for (const LinkOutcome& out : link->Advance(deadline)) {
      auto it = pending.find({out.sender, out.seq});
      if (it == pending.end()) continue;
      if (!out.delivered) {
        ++summary.link_drops[static_cast<size_t>(out.drop)];
        pending.erase(it);
        continue;
      }
      ++summary.accounting.delivered;
      const FrameHeader& h = HeaderOf(it->second);
      summary.arrival_latency_ms.push_back(static_cast<double>(out.arrival_ns - (h.sweep_start_ns + period_ns)) * 1e-6);
      WindowEntry<AnyMessage> e;
      e.sender = out.sender;
      e.seq = out.seq;
      e.sweep_start_ns = h.sweep_start_ns;
      e.arrival_ns = out.arrival_ns;
      e.payload = std::move(it->second);
      pending.erase(it);
      window.Insert(std::move(e), start_ns);
    }
    const auto set = window.Collect(start_ns);
    std::vector<FusedFrame> inputs;
    nlohmann::json senders = nlohmann::json::array(), dts = nlohmann::json::array();
    for (const auto& e : set) {
      const Pose6& pose = HeaderOf(const_cast<AnyMessage&>(e.payload)).pose;
      inputs.push_back({e.sender, e.delta_t_ns, pose, RelativePose6(receiver_pose, pose), &e.payload});
      summary.delta_t_ms.push_back(static_cast<double>(e.delta_t_ns) * 1e-6);
      senders.push_back(e.sender);
      dts.push_back(static_cast<double>(e.delta_t_ns) * 1e-6);
    }
    summary.fused_frames += inputs.size();
    V2V_ASSIGN_OR_RETURN(DetectionFrame det, processor->Fuse(frame, start_ns, inputs));
    det.header.sender_id = o.id;
    det.header.seq = static_cast<uint64_t>(frame);
    det.header.sweep_start_ns = start_ns;
    det.header.pose = ToPose6(receiver_pose);
    Status st = detection_writer->Publish(det);
    if (st.ok() && recorder) RecordSample(true, detections_topic, det);
    ros2::PredictedObjects objects;
    if (ros2_objects_writer || recorder) {
      PredictedObjectsOptions po;
      po.min_score = o.ros2_min_score;
      objects = ToPredictedObjects(det, po);
    }
    if (st.ok() && ros2_objects_writer) st = ros2_objects_writer->Publish(objects);
    summary.e2e_latency_ms.push_back(static_cast<double>(clock.NowNs() - (start_ns + period_ns)) * 1e-6);
    summary.cpu_ms_fuse += ThreadCpuMs() - c0;
    ++summary.sweeps;
    const auto sent = sent_log[frame];
    sent_log.erase(sent_log.begin(), sent_log.upper_bound(frame));
    if (metrics.is_open() || recorder) {
      // Since the previous sweep's line: samples rejected and link drops, by reason.
      nlohmann::json rejected = nlohmann::json::object(), drops = nlohmann::json::object();
      for (int r = 1; r < kNumRejectReasons; ++r) {
        const uint64_t n = summary.rejects.by_reason[static_cast<size_t>(r)] - reported.rejects.by_reason[static_cast<size_t>(r)];
        if (n) rejected[RejectReasonName(static_cast<RejectReason>(r))] = n;
      }
      for (size_t d = 1; d < summary.link_drops.size(); ++d)
        if (summary.link_drops[d] > reported.link_drops[d])
          drops[LinkDropName(static_cast<LinkDrop>(d))] = summary.link_drops[d] - reported.link_drops[d];
      reported.rejects = summary.rejects;
      reported.link_drops = summary.link_drops;
      nlohmann::json j{{"type", "sweep"}, {"id", o.id}, {"frame", frame}, {"t_ns", start_ns},
                       {"sent_bytes", sent.second}, {"crc32c", sent.first},
                       {"fused", inputs.size()}, {"senders", senders}, {"delta_t_ms", dts},
                       {"lateness_ms", static_cast<double>(lateness_ns) * 1e-6}, {"detections", det.detections.size()},
                       {"rejected", rejected}, {"link_drops", drops}};
      const std::string line = j.dump();
      if (metrics.is_open()) {
        metrics << line << "\n";
        metrics.flush();  // one write a sweep: the launcher's live progress reads these lines as they come
      }
      if (recorder) KeepRecording(recorder->Sweep(clock.NowNs(), det, receiver_pose, objects, line));
    }
    if (recorder) {
      const std::vector<SensorPoint> points = processor->SensedPoints(start_ns);
      if (!points.empty()) KeepRecording(recorder->Points(clock.NowNs(), start_ns, points, o.mcap_max_points));
    }
    if (recorder && o.ground_truth) KeepRecording(recorder->GroundTruth(clock.NowNs(), start_ns, o.ground_truth(frame)));
    return st;
  }
};

StatusOr<std::unique_ptr<VehicleNode>> VehicleNode::Create(const NodeOptions& options, SensorSource& sensor,
                                                           std::unique_ptr<SweepProcessor> processor) {
  if (!processor) return InvalidArgumentError("node: no sweep processor");
  if (sensor.SweepPeriodNs() <= 0) return InvalidArgumentError("node: the sensor's sweep period must be > 0");
  if (sensor.Schedule().empty() && !sensor.IsLive()) return InvalidArgumentError("node: the sensor schedules no sweeps");
  if (options.time_scale <= 0) return InvalidArgumentError("node: time scale must be > 0");
  if (sensor.IsLive() && (options.epoch_unix_ns != 0 || options.time_scale != 1.0))
    return InvalidArgumentError("node: a live sensor runs on the wall clock (epoch 0, time scale 1)");
  if (options.max_sweeps < 0) return InvalidArgumentError("node: max sweeps must be >= 0");
  std::unique_ptr<VehicleNode> node(new VehicleNode());
  auto impl = std::make_unique<Impl>();
  impl->o = options;
  impl->o.limits.self_id = options.id;
  impl->o.limits.known_senders = std::set<uint32_t>(options.fleet.begin(), options.fleet.end());
  impl->sensor = &sensor;
  impl->period_ns = sensor.SweepPeriodNs();
  impl->plausibility = SenderPlausibility(70.0, 5.0, impl->period_ns);  // a fleet shares one sweep rate
  impl->o.limits.max_age_ns = std::max(impl->o.limits.max_age_ns, options.window.max_age_ns + impl->period_ns);
  impl->processor = std::move(processor);
  impl->window = FusionWindow<AnyMessage>(options.window);
  impl->limiter = SenderRateLimiter(options.max_sender_rate_hz, options.max_sender_burst);
  impl->clock = SimClock(options.epoch_unix_ns, options.time_scale);
  impl->summary.id = options.id;
  V2V_ASSIGN_OR_RETURN(impl->link, CreateLinkModel(options.link, options.id));
  V2V_ASSIGN_OR_RETURN(impl->transport, CreateTransport(options.vendor, options.transport));
  auto topic = [&](const std::string& base) { return base + options.topic_suffix; };
  const std::string features = topic(DefaultTopicName(TopicKind::kFeatureFrame));
  const std::string lidar = topic(DefaultTopicName(TopicKind::kLidarFrame));
  const std::string shared = topic(kSharedOutputsTopic);
  const std::string detections = topic(DefaultTopicName(TopicKind::kDetectionFrame));
  impl->reader_topics[0] = features, impl->reader_topics[1] = lidar, impl->reader_topics[2] = shared;
  impl->detections_topic = detections;
  impl->secure = options.transport.security.enabled();
  QosProfile wq = SensorStreamQos();
  QosProfile rq = SensorStreamQos();
  rq.history_depth = 256;  // a reader hears every SDV: keep a sweep's worth from all of them, and a burst
  rq.max_samples = 256;
  if (impl->secure) {  // the permissions let vehicle_<id> write only in its own partition
    wq.partition = VehiclePartition(options.id);
    rq.partition = kAnyVehiclePartition;
  }
  Transport& tr = *impl->transport;
  V2V_ASSIGN_OR_RETURN(impl->feature_writer, tr.CreateWriter(TopicKind::kFeatureFrame, features, wq));
  V2V_ASSIGN_OR_RETURN(impl->feature_reader, tr.CreateReader(TopicKind::kFeatureFrame, features, rq));
  V2V_ASSIGN_OR_RETURN(impl->lidar_writer, tr.CreateWriter(TopicKind::kLidarFrame, lidar, wq));
  V2V_ASSIGN_OR_RETURN(impl->lidar_reader, tr.CreateReader(TopicKind::kLidarFrame, lidar, rq));
  V2V_ASSIGN_OR_RETURN(impl->shared_writer, tr.CreateWriter(TopicKind::kDetectionFrame, shared, wq));
  V2V_ASSIGN_OR_RETURN(impl->shared_reader, tr.CreateReader(TopicKind::kDetectionFrame, shared, rq));
  V2V_ASSIGN_OR_RETURN(impl->detection_writer, tr.CreateWriter(TopicKind::kDetectionFrame, detections, wq));
  if (!options.writer_registry_dir.empty()) {
    impl->registry.emplace(options.writer_registry_dir, std::time(nullptr));
    V2V_RETURN_IF_ERROR(impl->registry->Publish(options.id, {impl->feature_writer->Id(), impl->lidar_writer->Id(), impl->shared_writer->Id()}));
    impl->peers_unpinned = options.fleet.size();
  }
  if (!options.ros2_objects_topic.empty()) {
    V2V_ASSIGN_OR_RETURN(impl->ros2_objects_writer, tr.CreateWriter(TopicKind::kRos2PredictedObjects,
                                                                    DdsTopicOfRos2(options.ros2_objects_topic),
                                                                    Ros2ObjectsQos()));
  }
  if (!options.mcap_path.empty()) {
    V2V_ASSIGN_OR_RETURN(impl->recorder, NodeRecorder::Open(options.mcap_path, options.id, options.mcap_run_json));
  }
  if (!options.metrics_path.empty()) {
    impl->metrics.open(options.metrics_path, std::ios::out | std::ios::trunc);
    if (!impl->metrics) return IoError("node: cannot write metrics file " + options.metrics_path);
  }
  node->impl_ = std::move(impl);
  return node;
}

VehicleNode::~VehicleNode() = default;

StatusOr<NodeSummary> VehicleNode::Run() {
  Impl& m = *impl_;
  for (const SweepSlot& s : m.sensor->Schedule()) m.Schedule(s, s.start_ns + m.period_ns);
  if (!m.sensor->IsLive() && !m.sensor->Schedule().empty()) m.run_start_ns = m.sensor->Schedule().front().start_ns;
  if (m.sensor->IsLive()) m.live_sweeps = static_cast<int>(m.sensor->Schedule().size());
  for (;;) {
    if (stop_.load()) break;
    m.WaitForNextEvent(stop_);
    if (!m.sensor_status.ok()) return m.sensor_status;
    if (stop_.load() || m.events.empty()) break;
    const NodeEvent e = m.events.top();
    m.events.pop();
    const int64_t lateness = m.clock.NowNs() - e.t;
    if (lateness > m.o.miss_tolerance_ns) ++m.summary.deadline_misses;
    const Status s = e.kind == 0 ? m.Publish(e.frame, e.start) : m.Deadline(e.frame, e.start, lateness);
    if (!s.ok()) return s;
  }
  m.summary.stopped_early = stop_.load();
  // Best-effort samples still in flight die with the writer: give the last sweep's
  // DetectionFrame time to reach subscribers (the scorer) before the entities go.
  if (!m.summary.stopped_early) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  m.summary.window = m.window.counters();
  m.summary.stage_cpu_ms = m.processor->StageCpuMs();
  m.summary.fuse_rejected = m.processor->Rejections();
  m.summary.sensor_rejected = m.sensor->Rejections();
  m.summary.sender_rebinds = m.bindings.rebinds();
  if (m.recorder) {
    const Status r = m.recorder->Close();
    if (!r.ok()) m.summary.record_error = r.message();
  }
  m.Account();
  if (m.metrics.is_open()) {
    m.metrics << NodeSummaryToJson(m.summary) << "\n";
    m.metrics.flush();
  }
  return m.summary;
}

std::string NodeSummaryToJson(const NodeSummary& s) {
  nlohmann::json j;
  j["type"] = "summary";
  j["id"] = s.id;
  j["sweeps"] = s.sweeps;
  j["sent_frames"] = s.sent_frames;
  j["sent_bytes"] = s.sent_bytes;
  j["received_samples"] = s.received_samples;
  j["received_bytes"] = s.received_bytes;
  j["fused_frames"] = s.fused_frames;
  j["deadline_misses"] = s.deadline_misses;
  j["stopped_early"] = s.stopped_early;
  nlohmann::json rej;
  for (int r = 1; r < kNumRejectReasons; ++r)
    if (s.rejects.by_reason[static_cast<size_t>(r)]) rej[RejectReasonName(static_cast<RejectReason>(r))] = s.rejects.by_reason[static_cast<size_t>(r)];
  j["rejected"] = rej.is_null() ? nlohmann::json::object() : rej;
  nlohmann::json drops;
  for (int d = 1; d < 4; ++d) drops[LinkDropName(static_cast<LinkDrop>(d))] = s.link_drops[static_cast<size_t>(d)];
  j["link_drops"] = drops;
  j["window"] = {{"accepted", s.window.accepted}, {"duplicate", s.window.duplicate},
                 {"out_of_order", s.window.out_of_order}, {"stale", s.window.stale},
                 {"late", s.window.late}, {"replaced", s.window.replaced}};
  j["arrival_latency_ms"] = s.arrival_latency_ms;
  j["delta_t_ms"] = s.delta_t_ms;
  j["e2e_latency_ms"] = s.e2e_latency_ms;
  j["cpu_ms"] = {{"publish", s.cpu_ms_publish}, {"receive", s.cpu_ms_receive}, {"fuse", s.cpu_ms_fuse}};
  nlohmann::json stages = nlohmann::json::object(), dropped = nlohmann::json::object();
  for (const auto& [name, ms] : s.stage_cpu_ms) stages[name] = ms;
  for (const auto& [name, n] : s.fuse_rejected) dropped[name] = n;
  j["stage_cpu_ms"] = stages;
  j["fuse_rejected"] = dropped;
  nlohmann::json sensor = nlohmann::json::object();
  for (const auto& [name, n] : s.sensor_rejected) sensor[name] = n;
  j["sensor_rejected"] = sensor;
  j["sender_rebinds"] = s.sender_rebinds;
  j["pinned_senders"] = s.pinned_senders;
  if (!s.record_error.empty()) j["record_error"] = s.record_error;
  const SampleAccounting& a = s.accounting;
  j["accounting"] = {{"own_samples", a.own_samples}, {"received", a.received}, {"rejected", a.rejected},
                     {"link_dropped", a.link_dropped}, {"in_link_at_end", a.in_link_at_end}, {"delivered", a.delivered},
                     {"window_dropped", a.window_dropped}, {"replaced", a.replaced}, {"held_at_end", a.held_at_end},
                     {"fused", a.fused}, {"fused_unused", a.fused_unused}, {"dds_lost", a.dds_lost},
                     {"dds_rejected", a.dds_rejected}, {"unseen", a.unseen}, {"balanced", a.Balanced()}};
  return j.dump();
}

}  // namespace v2v::runtime
