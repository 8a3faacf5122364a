// Raw Cyclone DDS FeatureFrame path for the transport benchmark.
#include <dds/dds.h>

#include <vector>

#include "runtime/transport/builtin_configs.h"
#include "runtime/transport/raw_path.h"
#include "runtime/transport/transport_internal.h"
#include "v2v_messages.h"

namespace v2v::runtime::internal {
namespace {

class CycloneRaw final : public RawFeaturePath {
 public:
  CycloneRaw(dds_entity_t p, dds_entity_t e, bool writer) : participant_(p), entity_(e), writer_(writer) {
    if (!writer_) {
      ws_ = dds_create_waitset(p);
      dds_waitset_attach(ws_, dds_create_readcondition(e, DDS_ANY_STATE), 0);
    }
  }
  ~CycloneRaw() override { dds_delete(participant_); }
  Status Publish(uint64_t seq, int64_t send_ns, size_t bytes) override {
    buffer_.resize(bytes);
    v2v_FeatureFrame s{};
    s.header.seq = seq;
    s.header.sweep_start_ns = send_ns;
    s.header.pose.qw = 1;
    s.header.version_major = 1;
    s.bitstream._buffer = buffer_.data();
    s.bitstream._length = s.bitstream._maximum = static_cast<uint32_t>(bytes);
    s.bitstream._release = false;
    return dds_write(entity_, &s) == DDS_RETCODE_OK ? Status::Ok() : Status(StatusCode::kUnavailable, "cyclone raw write");
  }
  size_t Take(std::vector<std::pair<uint64_t, int64_t>>* out) override {
    size_t n_total = 0;
    while (true) {
      void* samples[16] = {nullptr};
      dds_sample_info_t infos[16];
      const dds_return_t n = dds_take(entity_, samples, infos, 16, 16);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* s = static_cast<const v2v_FeatureFrame*>(samples[i]);
        out->emplace_back(s->header.seq, s->header.sweep_start_ns);
        ++n_total;
      }
      dds_return_loan(entity_, samples, n);
    }
    return n_total;
  }
  bool WaitForData(int64_t timeout_ns) override { return dds_waitset_wait(ws_, nullptr, 0, timeout_ns) > 0; }
  int Matched() override {
    if (writer_) {
      dds_publication_matched_status_t s;
      return dds_get_publication_matched_status(entity_, &s) == DDS_RETCODE_OK ? static_cast<int>(s.current_count) : 0;
    }
    dds_subscription_matched_status_t s;
    return dds_get_subscription_matched_status(entity_, &s) == DDS_RETCODE_OK ? static_cast<int>(s.current_count) : 0;
  }

 private:
  dds_entity_t participant_, entity_, ws_ = 0;
  bool writer_;
  std::vector<uint8_t> buffer_;
};

}  // namespace

StatusOr<std::unique_ptr<RawFeaturePath>> CreateCycloneRaw(bool writer, const std::string& topic, const QosProfile& q) {
  const dds_entity_t d = dds_create_domain(0, kBuiltinCycloneXml);
  if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) return Status(StatusCode::kUnavailable, "cyclone raw domain");
  const dds_entity_t p = dds_create_participant(0, nullptr, nullptr);
  if (p < 0) return Status(StatusCode::kUnavailable, "cyclone raw participant");
  const dds_entity_t t = dds_create_topic(p, &v2v_FeatureFrame_desc, topic.c_str(), nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       q.max_blocking_ns);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.history_depth);
  dds_qset_resource_limits(qos, q.max_samples, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  const dds_entity_t e = writer ? dds_create_writer(p, t, qos, nullptr) : dds_create_reader(p, t, qos, nullptr);
  dds_delete_qos(qos);
  if (e < 0) return Status(StatusCode::kUnavailable, "cyclone raw endpoint");
  return std::unique_ptr<RawFeaturePath>(new CycloneRaw(p, e, writer));
}

}  // namespace v2v::runtime::internal
