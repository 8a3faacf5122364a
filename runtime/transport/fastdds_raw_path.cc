// Raw Fast DDS FeatureFrame path for the transport benchmark.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "runtime/transport/builtin_configs.h"
#include "runtime/transport/raw_path.h"
#include "runtime/transport/transport_internal.h"
#include "v2v_messagesPubSubTypes.h"

namespace v2v::runtime::internal {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

class FastRaw final : public RawFeaturePath {
 public:
  FastRaw(dds::DomainParticipant* p, dds::DataWriter* w, dds::DataReader* r) : p_(p), w_(w), r_(r) {}
  ~FastRaw() override {
    p_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(p_);
  }
  Status Publish(uint64_t seq, int64_t send_ns, size_t bytes) override {
    sample_.header().seq(seq);
    sample_.header().sweep_start_ns(send_ns);
    sample_.header().version_major(1);
    sample_.bitstream().resize(bytes);
    return w_->write(&sample_) ? Status::Ok() : Status(StatusCode::kUnavailable, "fastdds raw write");
  }
  size_t Take(std::vector<std::pair<uint64_t, int64_t>>* out) override {
    size_t n = 0;
    dds::SampleInfo info;
    while (r_->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      out->emplace_back(sample_.header().seq(), sample_.header().sweep_start_ns());
      ++n;
    }
    return n;
  }
  bool WaitForData(int64_t timeout_ns) override {
    if (r_->get_unread_count() > 0) return true;
    return r_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, static_cast<uint32_t>(timeout_ns)));
  }
  int Matched() override {
    if (w_) {
      dds::PublicationMatchedStatus s;
      w_->get_publication_matched_status(s);
      return s.current_count;
    }
    dds::SubscriptionMatchedStatus s;
    r_->get_subscription_matched_status(s);
    return s.current_count;
  }

 private:
  dds::DomainParticipant* p_;
  dds::DataWriter* w_;
  dds::DataReader* r_;
  ::v2v::FeatureFrame sample_;
};

}  // namespace

StatusOr<std::unique_ptr<RawFeaturePath>> CreateFastDdsRaw(bool writer, const std::string& topic, const QosProfile& q) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  const Status s = EnsureFastDdsProfiles(kBuiltinFastDdsXml, "the built-in config");
  if (!s.ok()) return s;
  dds::DomainParticipant* p = factory->create_participant_with_profile(0, "v2v_participant");
  if (!p) return Status(StatusCode::kUnavailable, "fastdds raw participant");
  dds::TypeSupport type(new ::v2v::FeatureFramePubSubType());
  type.register_type(p);
  dds::Topic* t = p->create_topic(topic, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  const auto kind = q.reliability == Reliability::kReliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  if (writer) {
    dds::Publisher* pub = p->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    dds::DataWriterQos wq = pub->get_default_datawriter_qos();
    wq.reliability().kind = kind;
    wq.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = q.history_depth;
    wq.publish_mode().kind = dds::ASYNCHRONOUS_PUBLISH_MODE;
    wq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    wq.latency_budget().duration = eprosima::fastrtps::c_TimeZero;
    wq.deadline().period = eprosima::fastrtps::c_TimeInfinite;
    wq.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    return std::unique_ptr<RawFeaturePath>(new FastRaw(p, pub->create_datawriter(t, wq), nullptr));
  }
  dds::Subscriber* sub = p->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  dds::DataReaderQos rq = sub->get_default_datareader_qos();
  rq.reliability().kind = kind;
  rq.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = q.history_depth;
  rq.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return std::unique_ptr<RawFeaturePath>(new FastRaw(p, nullptr, sub->create_datareader(t, rq)));
}

}  // namespace v2v::runtime::internal
