// Fast DDS backend (C++ API, 2.9). Profiles are loaded from XML before any participant is
// created (Fast DDS applies <participant> profiles only at creation); every QoS policy we
// rely on is then set explicitly on each endpoint.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <map>
#include <mutex>
#include <unistd.h>

#include "runtime/transport/builtin_configs.h"
#include "runtime/transport/fastdds_ros2.h"
#include "runtime/transport/fastdds_v2v_types.h"
#include "runtime/transport/transport_internal.h"
#include "v2v_messagesPubSubTypes.h"

namespace v2v::runtime::internal {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

constexpr const char* kParticipantProfile = "v2v_participant";

Status FastError(const std::string& what) { return Status(StatusCode::kUnavailable, "fastdds: " + what); }

dds::TypeSupport MakeType(TopicKind k) {
  switch (k) {
    case TopicKind::kFeatureFrame: return dds::TypeSupport(new ::v2v::FeatureFramePubSubType());
    case TopicKind::kLidarFrame: return dds::TypeSupport(new ::v2v::LidarFramePubSubType());
    case TopicKind::kDetectionFrame: return dds::TypeSupport(new ::v2v::DetectionFramePubSubType());
    case TopicKind::kFleetControl: return dds::TypeSupport(new ::v2v::FleetControlPubSubType());
    case TopicKind::kRos2PredictedObjects:
    case TopicKind::kRos2PointCloud2:
    case TopicKind::kRos2Odometry: return FastRos2Type(k);
  }
  return dds::TypeSupport(nullptr);
}

eprosima::fastrtps::Duration_t Dur(int64_t ns) {
  if (ns <= 0) return eprosima::fastrtps::c_TimeInfinite;
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1'000'000'000),
                                        static_cast<uint32_t>(ns % 1'000'000'000));
}

template <typename Qos>
void ApplyCommon(const QosProfile& q, Qos* qos) {
  qos->reliability().kind =
      q.reliability == Reliability::kReliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos->reliability().max_blocking_time = Dur(q.max_blocking_ns);
  qos->durability().kind =
      q.durability == Durability::kTransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  qos->history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos->history().depth = q.history_depth;
  qos->deadline().period = Dur(q.deadline_ns);
  qos->lifespan().duration = Dur(q.lifespan_ns);
  qos->latency_budget().duration = q.latency_budget_ns > 0 ? Dur(q.latency_budget_ns) : eprosima::fastrtps::c_TimeZero;
  qos->resource_limits().max_samples = q.max_samples;
  qos->resource_limits().max_instances = 1;
  qos->resource_limits().max_samples_per_instance = q.max_samples;
  qos->resource_limits().allocated_samples = std::min(q.max_samples, 4);
  // Payloads are unbounded sequences: allocate per sample instead of preallocating the
  // generated (tiny) maximum size.
  qos->endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
}

std::string GuidKey(const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::string key(reinterpret_cast<const char*>(guid.guidPrefix.value), sizeof(guid.guidPrefix.value));
  key.append(reinterpret_cast<const char*>(guid.entityId.value), sizeof(guid.entityId.value));
  return key;
}

uint64_t WriterId(const eprosima::fastrtps::rtps::GUID_t& guid) {
  const std::string key = GuidKey(guid);
  return WriterIdOfGuid(reinterpret_cast<const uint8_t*>(key.data()));
}

// Writer GUID -> first partition, from discovery (Fast DDS 2.9 has no
// get_matched_publication_data); read by the readers of the same participant.
class PartitionDirectory final : public dds::DomainParticipantListener {
 public:
  void on_publisher_discovery(dds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    const std::string key = GuidKey(info.info.guid());
    std::lock_guard<std::mutex> lock(mu_);
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER) {
      partitions_.erase(key);
      return;
    }
    const std::vector<std::string> names = info.info.m_qos.m_partition.names();
    partitions_[key] = names.empty() ? std::string() : names.front();
  }
  std::string Lookup(const std::string& key) {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = partitions_.find(key);
    return it == partitions_.end() ? std::string() : it->second;
  }

 private:
  std::mutex mu_;
  std::map<std::string, std::string> partitions_;
};

class FastWriter final : public Writer {
 public:
  FastWriter(dds::Publisher* pub, dds::DataWriter* w, TopicKind kind)
      : pub_(pub), writer_(w), kind_(kind), id_(WriterId(w->guid())) {}
  ~FastWriter() override { pub_->delete_datawriter(writer_); }
  uint64_t Id() const override { return id_; }

  Status Publish(const AnyMessage& m) override {
    if (KindOf(m) != kind_) return InvalidArgumentError("message type does not match the writer's topic");
    bool ok = false;
    switch (kind_) {
      case TopicKind::kFeatureFrame: {
        ::v2v::FeatureFrame s = ToFast(std::get<FeatureFrame>(m));
        ok = writer_->write(&s);
        break;
      }
      case TopicKind::kLidarFrame: {
        ::v2v::LidarFrame s = ToFast(std::get<LidarFrame>(m));
        ok = writer_->write(&s);
        break;
      }
      case TopicKind::kDetectionFrame: {
        ::v2v::DetectionFrame s = ToFast(std::get<DetectionFrame>(m));
        ok = writer_->write(&s);
        break;
      }
      case TopicKind::kFleetControl: {
        ::v2v::FleetControl s = ToFast(std::get<FleetControl>(m));
        ok = writer_->write(&s);
        break;
      }
      case TopicKind::kRos2PredictedObjects:
      case TopicKind::kRos2PointCloud2:
      case TopicKind::kRos2Odometry: ok = FastWriteRos2(writer_, m); break;
    }
    return ok ? Status::Ok() : FastError("write failed");
  }

  EndpointStatus GetStatus() override {
    EndpointStatus s;
    dds::PublicationMatchedStatus pm;
    if (writer_->get_publication_matched_status(pm) == ReturnCode_t::RETCODE_OK) s.matched = pm.current_count;
    dds::OfferedDeadlineMissedStatus dm;
    if (writer_->get_offered_deadline_missed_status(dm) == ReturnCode_t::RETCODE_OK)
      s.deadline_missed = static_cast<uint64_t>(dm.total_count);
    return s;
  }

 private:
  dds::Publisher* pub_;
  dds::DataWriter* writer_;
  TopicKind kind_;
  uint64_t id_;
};

class FastReader final : public Reader {
 public:
  FastReader(dds::Subscriber* sub, dds::DataReader* r, TopicKind kind, PartitionDirectory* partitions)
      : sub_(sub), reader_(r), kind_(kind), partitions_(partitions) {}
  ~FastReader() override { sub_->delete_datareader(reader_); }

  StatusOr<size_t> Take(std::vector<Received>* out, size_t max) override {
    size_t taken = 0;
    while (taken < max) {
      dds::SampleInfo info;
      Received r;
      ReturnCode_t rc = ReturnCode_t::RETCODE_NO_DATA;
      switch (kind_) {
        case TopicKind::kFeatureFrame: rc = TakeV2v<::v2v::FeatureFrame>(&r.message, &info); break;
        case TopicKind::kLidarFrame: rc = TakeV2v<::v2v::LidarFrame>(&r.message, &info); break;
        case TopicKind::kDetectionFrame: rc = TakeV2v<::v2v::DetectionFrame>(&r.message, &info); break;
        case TopicKind::kFleetControl: rc = TakeV2v<::v2v::FleetControl>(&r.message, &info); break;
        case TopicKind::kRos2PredictedObjects:
        case TopicKind::kRos2PointCloud2:
        case TopicKind::kRos2Odometry: rc = FastTakeRos2(reader_, kind_, &r.message, &info); break;
      }
      if (rc == ReturnCode_t::RETCODE_NO_DATA) break;
      if (rc != ReturnCode_t::RETCODE_OK) return FastError("take_next_sample failed");
      if (!info.valid_data) continue;
      r.info.source_timestamp_ns = info.source_timestamp.to_ns();
      const std::string key = GuidKey(info.sample_identity.writer_guid());
      r.info.writer_id = WriterId(info.sample_identity.writer_guid());
      r.info.writer_partition = partitions_->Lookup(key);
      out->push_back(std::move(r));
      ++taken;
    }
    return taken;
  }

  bool WaitForData(int64_t timeout_ns) override {
    if (reader_->get_unread_count() > 0) return true;
    return reader_->wait_for_unread_message(Dur(std::max<int64_t>(timeout_ns, 1)));
  }

  EndpointStatus GetStatus() override {
    EndpointStatus s;
    dds::SubscriptionMatchedStatus sm;
    if (reader_->get_subscription_matched_status(sm) == ReturnCode_t::RETCODE_OK) s.matched = sm.current_count;
    dds::RequestedDeadlineMissedStatus dm;
    if (reader_->get_requested_deadline_missed_status(dm) == ReturnCode_t::RETCODE_OK)
      s.deadline_missed = static_cast<uint64_t>(dm.total_count);
    dds::SampleLostStatus sl;
    if (reader_->get_sample_lost_status(sl) == ReturnCode_t::RETCODE_OK) s.samples_lost = static_cast<uint64_t>(sl.total_count);
    dds::SampleRejectedStatus sr;
    if (reader_->get_sample_rejected_status(sr) == ReturnCode_t::RETCODE_OK)
      s.samples_rejected = static_cast<uint64_t>(sr.total_count);
    return s;
  }

 private:
  // take_next_sample of a v2v kind; on OK with valid data, *out holds the converted sample.
  template <typename FastType>
  ReturnCode_t TakeV2v(AnyMessage* out, dds::SampleInfo* info) {
    FastType s;
    const ReturnCode_t rc = reader_->take_next_sample(&s, info);
    if (rc == ReturnCode_t::RETCODE_OK && info->valid_data) *out = FromFast(std::move(s));
    return rc;
  }

  dds::Subscriber* sub_;
  dds::DataReader* reader_;
  TopicKind kind_;
  PartitionDirectory* partitions_;
};

class FastTransport final : public Transport {
 public:
  FastTransport(dds::DomainParticipant* p, std::unique_ptr<PartitionDirectory> partitions)
      : participant_(p), partitions_(std::move(partitions)) {}
  ~FastTransport() override {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Vendor vendor() const override { return Vendor::kFastDds; }

  StatusOr<std::unique_ptr<Writer>> CreateWriter(TopicKind kind, const std::string& topic,
                                                 const QosProfile& q) override {
    V2V_ASSIGN_OR_RETURN(dds::Topic * t, Topic(kind, topic));
    V2V_ASSIGN_OR_RETURN(dds::Publisher * publisher, PublisherFor(q.partition));
    dds::DataWriterQos qos = publisher->get_default_datawriter_qos();
    ApplyCommon(q, &qos);
    // Large frames are fragmented; asynchronous publication keeps write() from blocking
    // the sweep loop on socket pressure.
    qos.publish_mode().kind = dds::ASYNCHRONOUS_PUBLISH_MODE;
    dds::DataWriter* w = publisher->create_datawriter(t, qos);
    if (w == nullptr) return FastError("create_datawriter failed for " + topic + Denied(q.partition));
    return std::unique_ptr<Writer>(new FastWriter(publisher, w, kind));
  }

  StatusOr<std::unique_ptr<Reader>> CreateReader(TopicKind kind, const std::string& topic,
                                                 const QosProfile& q) override {
    V2V_ASSIGN_OR_RETURN(dds::Topic * t, Topic(kind, topic));
    V2V_ASSIGN_OR_RETURN(dds::Subscriber * subscriber, SubscriberFor(q.partition));
    dds::DataReaderQos qos = subscriber->get_default_datareader_qos();
    ApplyCommon(q, &qos);
    dds::DataReader* r = subscriber->create_datareader(t, qos);
    if (r == nullptr) return FastError("create_datareader failed for " + topic + Denied(q.partition));
    return std::unique_ptr<Reader>(new FastReader(subscriber, r, kind, partitions_.get()));
  }

 private:
  StatusOr<dds::Topic*> Topic(TopicKind kind, const std::string& name) {
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    dds::TypeSupport type = MakeType(kind);
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) return FastError("register_type failed");
    dds::Topic* t = participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) return FastError("create_topic failed for " + name);
    topics_[name] = t;
    return t;
  }

  static std::string Denied(const std::string& partition) {
    return " (partition '" + partition + "'; under DDS Security: not allowed by the permissions?)";
  }
  // Partition is a publisher/subscriber policy in Fast DDS: one of each per partition.
  StatusOr<dds::Publisher*> PublisherFor(const std::string& partition) {
    auto it = publishers_.find(partition);
    if (it != publishers_.end()) return it->second;
    dds::PublisherQos qos = dds::PUBLISHER_QOS_DEFAULT;
    if (!partition.empty()) qos.partition().push_back(partition.c_str());
    dds::Publisher* p = participant_->create_publisher(qos);
    if (p == nullptr) return FastError("create_publisher failed" + Denied(partition));
    return publishers_[partition] = p;
  }
  StatusOr<dds::Subscriber*> SubscriberFor(const std::string& partition) {
    auto it = subscribers_.find(partition);
    if (it != subscribers_.end()) return it->second;
    dds::SubscriberQos qos = dds::SUBSCRIBER_QOS_DEFAULT;
    if (!partition.empty()) qos.partition().push_back(partition.c_str());
    dds::Subscriber* s = participant_->create_subscriber(qos);
    if (s == nullptr) return FastError("create_subscriber failed" + Denied(partition));
    return subscribers_[partition] = s;
  }

  dds::DomainParticipant* participant_;
  std::unique_ptr<PartitionDirectory> partitions_;  // outlives the participant's callbacks
  std::map<std::string, dds::Publisher*> publishers_;
  std::map<std::string, dds::Subscriber*> subscribers_;
  std::map<std::string, dds::Topic*> topics_;
};

}  // namespace

Status EnsureFastDdsProfiles(const std::string& xml, const std::string& source) {
  // Profiles are process-wide in Fast DDS; load each distinct XML once, before the first
  // participant that uses it (loading the same profile twice is an error there).
  static std::mutex mu;
  static std::string loaded;
  std::lock_guard<std::mutex> lock(mu);
  if (loaded == xml) return Status::Ok();
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_string(xml.c_str(), xml.size()) !=
      ReturnCode_t::RETCODE_OK)
    return FastError("cannot load XML profiles from " + source);
  loaded = xml;
  return Status::Ok();
}

StatusOr<std::unique_ptr<Transport>> CreateFastDdsTransport(const TransportOptions& options) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  V2V_ASSIGN_OR_RETURN(std::string xml, VendorConfigXml(options, kBuiltinFastDdsXml));
  V2V_RETURN_IF_ERROR(EnsureFastDdsProfiles(xml, options.config_file.empty() ? "the built-in config" : options.config_file));
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(kParticipantProfile, qos) != ReturnCode_t::RETCODE_OK)
    return FastError("no participant profile '" + std::string(kParticipantProfile) + "' in the XML config");
  const SecurityFiles& sec = options.security;
  if (sec.enabled()) {
    // Fast DDS takes "file://" + path (so "file:///abs/path"); Cyclone takes "file:" + path.
    auto uri = [](const std::string& path) { return "file://" + path; };
    const std::pair<const char*, std::string> props[] = {
        {"dds.sec.auth.plugin", "builtin.PKI-DH"},
        {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(sec.identity_ca)},
        {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(sec.identity_certificate)},
        {"dds.sec.auth.builtin.PKI-DH.private_key", uri(sec.private_key)},
        {"dds.sec.access.plugin", "builtin.Access-Permissions"},
        {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(sec.permissions_ca)},
        {"dds.sec.access.builtin.Access-Permissions.governance", uri(sec.governance)},
        {"dds.sec.access.builtin.Access-Permissions.permissions", uri(sec.permissions)},
        {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
    };
    for (const auto& [name, value] : props) qos.properties().properties().emplace_back(name, value);
  }
  auto partitions = std::make_unique<PartitionDirectory>();
  // Discovery callbacks are not status-masked; no other callback is wanted.
  dds::DomainParticipant* p = factory->create_participant(static_cast<dds::DomainId_t>(options.domain_id), qos,
                                                          partitions.get(), dds::StatusMask::none());
  if (p == nullptr)
    return FastError(sec.enabled() ? "create_participant failed (security material rejected: see the Fast DDS log)"
                                   : "create_participant failed");
  return std::unique_ptr<Transport>(new FastTransport(p, std::move(partitions)));
}

}  // namespace v2v::runtime::internal
