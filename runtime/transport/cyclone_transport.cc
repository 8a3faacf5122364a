// Cyclone DDS backend (C API). Converts runtime messages to the idlc-generated C structs;
// outgoing sequences borrow our vectors' buffers (no copy), incoming samples are loaned
// from the reader cache and copied out before the loan is returned.
#include <dds/dds.h>

#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "core/atomic_file.h"
#include "runtime/transport/builtin_configs.h"
#include "runtime/transport/cyclone_ros2.h"
#include "runtime/transport/transport_internal.h"
#include "v2v_messages.h"

namespace v2v::runtime::internal {
namespace {

Status DdsError(const char* what, dds_return_t rc) {
  return Status(StatusCode::kUnavailable, std::string("cyclone: ") + what + ": " + dds_strretcode(rc));
}

const dds_topic_descriptor_t* Descriptor(TopicKind k) {
  switch (k) {
    case TopicKind::kFeatureFrame: return &v2v_FeatureFrame_desc;
    case TopicKind::kLidarFrame: return &v2v_LidarFrame_desc;
    case TopicKind::kDetectionFrame: return &v2v_DetectionFrame_desc;
    case TopicKind::kFleetControl: return &v2v_FleetControl_desc;
    case TopicKind::kRos2PredictedObjects:
    case TopicKind::kRos2PointCloud2:
    case TopicKind::kRos2Odometry: return CycloneRos2Descriptor(k);
  }
  return nullptr;
}

dds_qos_t* MakeQos(const QosProfile& q, TopicKind kind) {
  dds_qos_t* qos = dds_create_qos();
  // ROS 2 types go as XCDR1, as rmw_cyclonedds sends them (idl/ros2/README.md).
  if (IsRos2Kind(kind)) {
    const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(qos, 1, xcdr1);
  }
  auto dur = [](int64_t ns) { return ns > 0 ? static_cast<dds_duration_t>(ns) : DDS_INFINITY; };
  dds_qset_reliability(qos, q.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       q.max_blocking_ns);
  dds_qset_durability(qos, q.durability == Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                        : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.history_depth);
  dds_qset_deadline(qos, dur(q.deadline_ns));
  dds_qset_lifespan(qos, dur(q.lifespan_ns));
  dds_qset_latency_budget(qos, q.latency_budget_ns);
  dds_qset_resource_limits(qos, q.max_samples, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  if (q.durability == Durability::kTransientLocal)
    dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, q.history_depth, q.max_samples, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED);
  if (!q.partition.empty()) dds_qset_partition1(qos, q.partition.c_str());
  return qos;
}

// The security plugins configured per participant through QoS properties (the same
// "dds.sec.*" names the XML <Security> section maps to), so that one process may hold
// participants of different identities (the launcher, the tests).
dds_qos_t* MakeParticipantQos(const SecurityFiles& sec) {
  if (!sec.enabled()) return nullptr;
  dds_qos_t* qos = dds_create_qos();
  const std::string dir = V2V_CYCLONE_SECURITY_DIR;
  auto uri = [](const std::string& path) { return "file:" + path; };
  const std::pair<const char*, std::string> props[] = {
      {"dds.sec.auth.library.path", dir + "/libdds_security_auth.so"},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", uri(sec.identity_ca)},
      {"dds.sec.auth.identity_certificate", uri(sec.identity_certificate)},
      {"dds.sec.auth.private_key", uri(sec.private_key)},
      {"dds.sec.access.library.path", dir + "/libdds_security_ac.so"},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", uri(sec.permissions_ca)},
      {"dds.sec.access.governance", uri(sec.governance)},
      {"dds.sec.access.permissions", uri(sec.permissions)},
      {"dds.sec.crypto.library.path", dir + "/libdds_security_crypto.so"},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
  };
  for (const auto& [name, value] : props) dds_qset_prop(qos, name, value.c_str());
  return qos;
}

void ToC(const FrameHeader& h, v2v_FrameHeader* c) {
  c->sender_id = h.sender_id;
  c->seq = h.seq;
  c->sweep_start_ns = h.sweep_start_ns;
  c->pose = {h.pose.x, h.pose.y, h.pose.z, h.pose.qw, h.pose.qx, h.pose.qy, h.pose.qz};
  c->version_major = h.version_major;
  c->version_minor = h.version_minor;
}

FrameHeader FromC(const v2v_FrameHeader& c) {
  FrameHeader h;
  h.sender_id = c.sender_id;
  h.seq = c.seq;
  h.sweep_start_ns = c.sweep_start_ns;
  h.pose = {c.pose.x, c.pose.y, c.pose.z, c.pose.qw, c.pose.qx, c.pose.qy, c.pose.qz};
  h.version_major = c.version_major;
  h.version_minor = c.version_minor;
  return h;
}

template <typename Seq, typename T>
void Borrow(Seq* s, const std::vector<T>& v) {
  s->_maximum = s->_length = static_cast<uint32_t>(v.size());
  s->_buffer = const_cast<std::remove_pointer_t<decltype(s->_buffer)>*>(
      reinterpret_cast<const std::remove_pointer_t<decltype(s->_buffer)>*>(v.data()));
  s->_release = false;
}

class CycloneWriter final : public Writer {
 public:
  CycloneWriter(dds_entity_t writer, TopicKind kind) : writer_(writer), kind_(kind) {
    dds_guid_t g;
    if (dds_get_guid(writer_, &g) == DDS_RETCODE_OK) id_ = WriterIdOfGuid(g.v);
  }
  ~CycloneWriter() override { dds_delete(writer_); }
  uint64_t Id() const override { return id_; }

  Status Publish(const AnyMessage& m) override {
    if (KindOf(m) != kind_) return InvalidArgumentError("message type does not match the writer's topic");
    dds_return_t rc = DDS_RETCODE_OK;
    switch (kind_) {
      case TopicKind::kFeatureFrame: {
        const auto& f = std::get<FeatureFrame>(m);
        v2v_FeatureFrame c{};
        ToC(f.header, &c.header);
        c.codec_id = f.codec_id, c.codec_version = f.codec_version;
        c.channels = f.channels, c.height = f.height, c.width = f.width, c.crc32c = f.crc32c;
        Borrow(&c.bitstream, f.bitstream);
        rc = dds_write(writer_, &c);
        break;
      }
      case TopicKind::kLidarFrame: {
        const auto& f = std::get<LidarFrame>(m);
        v2v_LidarFrame c{};
        ToC(f.header, &c.header);
        c.codec_id = f.codec_id, c.codec_version = f.codec_version, c.num_points = f.num_points, c.crc32c = f.crc32c;
        Borrow(&c.payload, f.payload);
        rc = dds_write(writer_, &c);
        break;
      }
      case TopicKind::kDetectionFrame: {
        const auto& f = std::get<DetectionFrame>(m);
        std::vector<v2v_Detection> dets(f.detections.size());
        for (size_t i = 0; i < dets.size(); ++i) {
          const Detection& d = f.detections[i];
          dets[i] = {d.x, d.y, d.length, d.width, d.heading, d.score, {}};
          std::memcpy(dets[i].waypoints, d.waypoints.data(), sizeof(dets[i].waypoints));
        }
        v2v_DetectionFrame c{};
        ToC(f.header, &c.header);
        Borrow(&c.detections, dets);
        rc = dds_write(writer_, &c);
        break;
      }
      case TopicKind::kFleetControl: {
        const auto& f = std::get<FleetControl>(m);
        v2v_FleetControl c{f.command, f.epoch_unix_ns, f.time_scale, f.run_id};
        rc = dds_write(writer_, &c);
        break;
      }
      case TopicKind::kRos2PredictedObjects:
      case TopicKind::kRos2PointCloud2:
      case TopicKind::kRos2Odometry: rc = CycloneWriteRos2(writer_, m); break;
    }
    return rc == DDS_RETCODE_OK ? Status::Ok() : DdsError("write", rc);
  }

  EndpointStatus GetStatus() override {
    EndpointStatus s;
    dds_publication_matched_status_t pm;
    if (dds_get_publication_matched_status(writer_, &pm) == DDS_RETCODE_OK) s.matched = static_cast<int>(pm.current_count);
    dds_offered_deadline_missed_status_t dm;
    if (dds_get_offered_deadline_missed_status(writer_, &dm) == DDS_RETCODE_OK) s.deadline_missed = dm.total_count;
    return s;
  }

 private:
  dds_entity_t writer_;
  TopicKind kind_;
  uint64_t id_ = 0;
};

class CycloneReader final : public Reader {
 public:
  CycloneReader(dds_entity_t participant, dds_entity_t reader, TopicKind kind) : reader_(reader), kind_(kind) {
    waitset_ = dds_create_waitset(participant);
    condition_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
    dds_waitset_attach(waitset_, condition_, 0);
  }
  ~CycloneReader() override {
    dds_delete(waitset_);
    dds_delete(condition_);
    dds_delete(reader_);
  }

  StatusOr<size_t> Take(std::vector<Received>* out, size_t max) override {
    constexpr int kBatch = 16;
    size_t taken = 0;
    while (taken < max) {
      void* samples[kBatch] = {nullptr};
      dds_sample_info_t infos[kBatch];
      const int want = static_cast<int>(std::min<size_t>(kBatch, max - taken));
      const dds_return_t n = dds_take(reader_, samples, infos, static_cast<size_t>(want), static_cast<uint32_t>(want));
      if (n < 0) return DdsError("take", n);
      if (n == 0) break;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        Received r;
        r.info.source_timestamp_ns = infos[i].source_timestamp;
        const MatchedWriter& w = Matched(infos[i].publication_handle);
        r.info.writer_id = w.id;
        r.info.writer_partition = w.partition;
        r.message = Convert(samples[i]);
        out->push_back(std::move(r));
        ++taken;
      }
      dds_return_loan(reader_, samples, n);
      if (n < want) break;
    }
    return taken;
  }

  bool WaitForData(int64_t timeout_ns) override {
    return dds_waitset_wait(waitset_, nullptr, 0, static_cast<dds_duration_t>(timeout_ns)) > 0;
  }

  EndpointStatus GetStatus() override {
    EndpointStatus s;
    dds_subscription_matched_status_t sm;
    if (dds_get_subscription_matched_status(reader_, &sm) == DDS_RETCODE_OK) s.matched = static_cast<int>(sm.current_count);
    dds_requested_deadline_missed_status_t dm;
    if (dds_get_requested_deadline_missed_status(reader_, &dm) == DDS_RETCODE_OK) s.deadline_missed = dm.total_count;
    dds_sample_lost_status_t sl;
    if (dds_get_sample_lost_status(reader_, &sl) == DDS_RETCODE_OK) s.samples_lost = sl.total_count;
    dds_sample_rejected_status_t sr;
    if (dds_get_sample_rejected_status(reader_, &sr) == DDS_RETCODE_OK) s.samples_rejected = sr.total_count;
    return s;
  }

 private:
  // A matched writer's id and first partition, from discovery (cached per handle).
  struct MatchedWriter {
    uint64_t id = 0;
    std::string partition;
  };
  const MatchedWriter& Matched(dds_instance_handle_t handle) {
    auto it = matched_.find(handle);
    if (it != matched_.end()) return it->second;
    MatchedWriter w;
    if (dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader_, handle)) {
      w.id = WriterIdOfGuid(ep->key.v);
      uint32_t n = 0;
      char** names = nullptr;
      if (ep->qos != nullptr && dds_qget_partition(ep->qos, &n, &names)) {
        if (n > 0 && names[0] != nullptr) w.partition = names[0];
        for (uint32_t k = 0; k < n; ++k) dds_free(names[k]);
        dds_free(names);
      }
      dds_builtintopic_free_endpoint(ep);
    } else {
      return unmatched_;  // not matched (any more): do not cache
    }
    if (matched_.size() > 4096) matched_.clear();  // bounded under writer churn
    return matched_.emplace(handle, std::move(w)).first->second;
  }

  AnyMessage Convert(const void* sample) const {
    switch (kind_) {
      case TopicKind::kFeatureFrame: {
        const auto* c = static_cast<const v2v_FeatureFrame*>(sample);
        FeatureFrame f;
        f.header = FromC(c->header);
        f.codec_id = c->codec_id, f.codec_version = c->codec_version;
        f.channels = c->channels, f.height = c->height, f.width = c->width, f.crc32c = c->crc32c;
        f.bitstream.assign(c->bitstream._buffer, c->bitstream._buffer + c->bitstream._length);
        return f;
      }
      case TopicKind::kLidarFrame: {
        const auto* c = static_cast<const v2v_LidarFrame*>(sample);
        LidarFrame f;
        f.header = FromC(c->header);
        f.codec_id = c->codec_id, f.codec_version = c->codec_version, f.num_points = c->num_points, f.crc32c = c->crc32c;
        f.payload.assign(c->payload._buffer, c->payload._buffer + c->payload._length);
        return f;
      }
      case TopicKind::kDetectionFrame: {
        const auto* c = static_cast<const v2v_DetectionFrame*>(sample);
        DetectionFrame f;
        f.header = FromC(c->header);
        f.detections.resize(c->detections._length);
        for (uint32_t i = 0; i < c->detections._length; ++i) {
          const v2v_Detection& d = c->detections._buffer[i];
          Detection& o = f.detections[i];
          o.x = d.x, o.y = d.y, o.length = d.length, o.width = d.width, o.heading = d.heading, o.score = d.score;
          std::memcpy(o.waypoints.data(), d.waypoints, sizeof(d.waypoints));
        }
        return f;
      }
      case TopicKind::kFleetControl: {
        const auto* c = static_cast<const v2v_FleetControl*>(sample);
        return FleetControl{c->command, c->epoch_unix_ns, c->time_scale, c->run_id};
      }
      case TopicKind::kRos2PredictedObjects:
      case TopicKind::kRos2PointCloud2:
      case TopicKind::kRos2Odometry: return CycloneRos2FromSample(kind_, sample);
    }
    return FleetControl{};
  }

  dds_entity_t reader_;
  std::unordered_map<dds_instance_handle_t, MatchedWriter> matched_;
  const MatchedWriter unmatched_;
  dds_entity_t waitset_ = 0;
  dds_entity_t condition_ = 0;
  TopicKind kind_;
};

// The explicitly created domain lives until its last participant of this process is gone:
// left alive, its threads outlive main() and (with DDS Security) use OpenSSL after its
// atexit cleanup — a crash at exit.
class DomainRef {
 public:
  static StatusOr<std::shared_ptr<DomainRef>> Acquire(dds_domainid_t id, const std::string& xml) {
    static std::mutex mu;
    static std::map<dds_domainid_t, std::weak_ptr<DomainRef>> live;
    std::lock_guard<std::mutex> lock(mu);
    if (auto existing = live[id].lock()) return existing;
    const dds_entity_t d = dds_create_domain(id, xml.c_str());
    // Created elsewhere in this process (outside the runtime): use it, do not own it.
    if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) return DdsError("create_domain (check the XML config)", d);
    auto ref = std::shared_ptr<DomainRef>(new DomainRef(d > 0 ? d : 0));
    live[id] = ref;
    return ref;
  }
  ~DomainRef() {
    if (handle_ > 0) dds_delete(handle_);
  }

 private:
  explicit DomainRef(dds_entity_t h) : handle_(h) {}
  dds_entity_t handle_;
};

class CycloneTransport final : public Transport {
 public:
  CycloneTransport(dds_entity_t participant, std::shared_ptr<DomainRef> domain)
      : participant_(participant), domain_(std::move(domain)) {}
  ~CycloneTransport() override { dds_delete(participant_); }
  Vendor vendor() const override { return Vendor::kCyclone; }

  StatusOr<std::unique_ptr<Writer>> CreateWriter(TopicKind kind, const std::string& topic,
                                                 const QosProfile& q) override {
    V2V_ASSIGN_OR_RETURN(dds_entity_t t, Topic(kind, topic));
    dds_qos_t* qos = MakeQos(q, kind);
    const dds_entity_t w = dds_create_writer(participant_, t, qos, nullptr);
    dds_delete_qos(qos);
    if (w < 0) return DdsError("create_writer", w);
    return std::unique_ptr<Writer>(new CycloneWriter(w, kind));
  }

  StatusOr<std::unique_ptr<Reader>> CreateReader(TopicKind kind, const std::string& topic,
                                                 const QosProfile& q) override {
    V2V_ASSIGN_OR_RETURN(dds_entity_t t, Topic(kind, topic));
    dds_qos_t* qos = MakeQos(q, kind);
    const dds_entity_t r = dds_create_reader(participant_, t, qos, nullptr);
    dds_delete_qos(qos);
    if (r < 0) return DdsError("create_reader", r);
    return std::unique_ptr<Reader>(new CycloneReader(participant_, r, kind));
  }

 private:
  StatusOr<dds_entity_t> Topic(TopicKind kind, const std::string& name) {
    const dds_entity_t t = dds_create_topic(participant_, Descriptor(kind), name.c_str(), nullptr, nullptr);
    if (t < 0) return DdsError("create_topic", t);
    return t;
  }
  dds_entity_t participant_;
  std::shared_ptr<DomainRef> domain_;  // released after the participant
};

}  // namespace

StatusOr<std::unique_ptr<Transport>> CreateCycloneTransport(const TransportOptions& options) {
  V2V_ASSIGN_OR_RETURN(std::string xml, VendorConfigXml(options, kBuiltinCycloneXml));
  const dds_domainid_t domain = static_cast<dds_domainid_t>(options.domain_id);
  V2V_ASSIGN_OR_RETURN(std::shared_ptr<DomainRef> ref, DomainRef::Acquire(domain, xml));
  dds_qos_t* pqos = MakeParticipantQos(options.security);
  const dds_entity_t p = dds_create_participant(domain, pqos, nullptr);
  if (pqos != nullptr) dds_delete_qos(pqos);
  if (p < 0)
    return DdsError(options.security.enabled() ? "create_participant (security material rejected: see the Cyclone log)"
                                               : "create_participant",
                    p);
  return std::unique_ptr<Transport>(new CycloneTransport(p, std::move(ref)));
}

StatusOr<std::string> VendorConfigXml(const TransportOptions& options, const char* builtin) {
  if (options.config_file.empty()) return std::string(builtin);
  return ReadFile(options.config_file);
}

}  // namespace v2v::runtime::internal
