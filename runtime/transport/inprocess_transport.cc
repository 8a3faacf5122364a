// Vendor::kInProcess: the Transport interface without DDS (runtime/transport/transport.h).
// One bus per domain id, process-wide; a writer hands each sample to the matching readers
// (same topic, matching partition) under the bus lock, so delivery is synchronous and in
// write order; faults (TransportOptions::in_process) are drawn per sample from a seeded RNG.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <utility>

#include "runtime/sim_clock.h"
#include "runtime/transport/transport_internal.h"

namespace v2v::runtime::internal {
namespace {

// "sdv_*" matches "sdv_3"; otherwise partitions match when equal ("" is the default partition).
bool PartitionsMatch(const std::string& writer, const std::string& reader) {
  if (!reader.empty() && reader.back() == '*') return writer.compare(0, reader.size() - 1, reader, 0, reader.size() - 1) == 0;
  if (!writer.empty() && writer.back() == '*') return reader.compare(0, writer.size() - 1, writer, 0, writer.size() - 1) == 0;
  return writer == reader;
}

class Bus;

// A reader's queue: its KEEP_LAST history, samples becoming visible at their delivery time.
struct Inbox {
  std::string topic, partition;
  size_t depth = 1;
  std::deque<std::pair<int64_t, Received>> samples;  // (visible at, wall ns), in write order
  uint64_t overwritten = 0;                          // pushed out of the history before taken
  std::condition_variable arrived;
};

class Bus {
 public:
  static std::shared_ptr<Bus> ForDomain(int domain) {
    static std::mutex mu;
    static std::map<int, std::weak_ptr<Bus>> buses;
    std::lock_guard<std::mutex> lock(mu);
    std::shared_ptr<Bus> b = buses[domain].lock();
    if (!b) buses[domain] = b = std::make_shared<Bus>();
    return b;
  }

  // A topic has one type on a bus, as in DDS.
  Status Claim(const std::string& topic, TopicKind kind) {
    std::lock_guard<std::mutex> lock(mu);
    auto [it, fresh] = kinds.emplace(topic, kind);
    if (!fresh && it->second != kind) return InvalidArgumentError("in-process: topic " + topic + " has another type");
    return Status::Ok();
  }

  std::mutex mu;
  std::map<std::string, TopicKind> kinds;
  std::map<uint64_t, Inbox*> inboxes;  // by creation: a writer's fault draws follow a fixed order
  uint64_t next_inbox = 0;
  std::multiset<std::pair<std::string, std::string>> writers;  // (topic, partition)
  uint64_t next_writer_id = 1;
};

class InProcessWriter final : public Writer {
 public:
  InProcessWriter(std::shared_ptr<Bus> bus, TopicKind kind, std::string topic, std::string partition, InProcessFaults faults)
      : bus_(std::move(bus)), kind_(kind), topic_(std::move(topic)), partition_(std::move(partition)), faults_(faults) {
    std::lock_guard<std::mutex> lock(bus_->mu);
    id_ = bus_->next_writer_id++;
    rng_.seed(faults_.seed ^ (id_ * 0x9E3779B97F4A7C15ull));
    bus_->writers.emplace(topic_, partition_);
  }
  ~InProcessWriter() override {
    std::lock_guard<std::mutex> lock(bus_->mu);
    bus_->writers.erase(bus_->writers.find({topic_, partition_}));
  }

  uint64_t Id() const override { return id_; }

  Status Publish(const AnyMessage& m) override {
    if (KindOf(m) != kind_) return InvalidArgumentError("message type does not match the writer's topic");
    const int64_t now = SimClock::WallNowNs();
    std::lock_guard<std::mutex> lock(bus_->mu);
    for (const auto& [order, in] : bus_->inboxes) {
      if (in->topic != topic_ || !PartitionsMatch(partition_, in->partition)) continue;
      if (faults_.loss > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < faults_.loss) continue;
      Received r;
      r.message = m;
      r.info.source_timestamp_ns = now;
      r.info.writer_id = id_;
      r.info.writer_partition = partition_;
      in->samples.emplace_back(now + std::max<int64_t>(faults_.delay_ns, 0), std::move(r));
      if (in->samples.size() > in->depth) {
        in->samples.pop_front();
        ++in->overwritten;
      }
      in->arrived.notify_all();
    }
    return Status::Ok();
  }

  EndpointStatus GetStatus() override {
    EndpointStatus s;
    std::lock_guard<std::mutex> lock(bus_->mu);
    for (const auto& [order, in] : bus_->inboxes) s.matched += in->topic == topic_ && PartitionsMatch(partition_, in->partition);
    return s;
  }

 private:
  std::shared_ptr<Bus> bus_;
  TopicKind kind_;
  std::string topic_, partition_;
  InProcessFaults faults_;
  uint64_t id_ = 0;
  std::mt19937_64 rng_;
};

class InProcessReader final : public Reader {
 public:
  InProcessReader(std::shared_ptr<Bus> bus, std::string topic, std::string partition, size_t depth) : bus_(std::move(bus)) {
    inbox_.topic = std::move(topic);
    inbox_.partition = std::move(partition);
    inbox_.depth = std::max<size_t>(depth, 1);
    std::lock_guard<std::mutex> lock(bus_->mu);
    order_ = bus_->next_inbox++;
    bus_->inboxes.emplace(order_, &inbox_);
  }
  ~InProcessReader() override {
    std::lock_guard<std::mutex> lock(bus_->mu);
    bus_->inboxes.erase(order_);
  }

  StatusOr<size_t> Take(std::vector<Received>* out, size_t max) override {
    const int64_t now = SimClock::WallNowNs();
    std::lock_guard<std::mutex> lock(bus_->mu);
    size_t n = 0;
    // Delivery times rise with write order (one fixed delay), so the visible ones lead.
    while (n < max && !inbox_.samples.empty() && inbox_.samples.front().first <= now) {
      out->push_back(std::move(inbox_.samples.front().second));
      inbox_.samples.pop_front();
      ++n;
    }
    return n;
  }

  bool WaitForData(int64_t timeout_ns) override {
    const auto deadline = std::chrono::system_clock::now() + std::chrono::nanoseconds(std::max<int64_t>(timeout_ns, 0));
    std::unique_lock<std::mutex> lock(bus_->mu);
    for (;;) {
      const int64_t now = SimClock::WallNowNs();
      if (!inbox_.samples.empty() && inbox_.samples.front().first <= now) return true;
      auto until = deadline;
      if (!inbox_.samples.empty())
        until = std::min(until, std::chrono::system_clock::time_point(std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                    std::chrono::nanoseconds(inbox_.samples.front().first))));
      if (inbox_.arrived.wait_until(lock, until) == std::cv_status::timeout && std::chrono::system_clock::now() >= deadline) {
        return !inbox_.samples.empty() && inbox_.samples.front().first <= SimClock::WallNowNs();
      }
    }
  }

  EndpointStatus GetStatus() override {
    EndpointStatus s;
    std::lock_guard<std::mutex> lock(bus_->mu);
    for (const auto& [topic, partition] : bus_->writers) s.matched += topic == inbox_.topic && PartitionsMatch(partition, inbox_.partition);
    s.samples_lost = inbox_.overwritten;  // what DDS would drop from a KEEP_LAST history unseen
    return s;
  }

 private:
  std::shared_ptr<Bus> bus_;
  Inbox inbox_;
  uint64_t order_ = 0;
};

class InProcessTransport final : public Transport {
 public:
  InProcessTransport(std::shared_ptr<Bus> bus, InProcessFaults faults) : bus_(std::move(bus)), faults_(faults) {}
  Vendor vendor() const override { return Vendor::kInProcess; }

  StatusOr<std::unique_ptr<Writer>> CreateWriter(TopicKind kind, const std::string& topic, const QosProfile& q) override {
    V2V_RETURN_IF_ERROR(bus_->Claim(topic, kind));
    return std::unique_ptr<Writer>(new InProcessWriter(bus_, kind, topic, q.partition, faults_));
  }
  StatusOr<std::unique_ptr<Reader>> CreateReader(TopicKind kind, const std::string& topic, const QosProfile& q) override {
    V2V_RETURN_IF_ERROR(bus_->Claim(topic, kind));
    return std::unique_ptr<Reader>(new InProcessReader(bus_, topic, q.partition, static_cast<size_t>(std::max(q.history_depth, 1))));
  }

 private:
  std::shared_ptr<Bus> bus_;
  InProcessFaults faults_;
};

}  // namespace

StatusOr<std::unique_ptr<Transport>> CreateInProcessTransport(const TransportOptions& options) {
  const InProcessFaults& f = options.in_process;
  if (!(f.loss >= 0 && f.loss <= 1)) return InvalidArgumentError("in-process: loss must be in [0, 1]");
  if (f.delay_ns < 0) return InvalidArgumentError("in-process: delay must be >= 0");
  if (options.security.enabled()) return InvalidArgumentError("in-process: no DDS Security (use a DDS vendor)");
  return std::unique_ptr<Transport>(new InProcessTransport(Bus::ForDomain(options.domain_id), f));
}

}  // namespace v2v::runtime::internal
