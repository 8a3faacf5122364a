// Transport: the vendor-neutral DDS interface of the runtime, in the spirit of ROS 2's rmw —
// create writers/readers for a topic with one of our QoS profiles, publish, take with
// sample info, and read status counters (matched, deadline missed, sample lost/rejected).
// Nothing else. Two backends (Cyclone DDS C API, Fast DDS C++ API) implement it, chosen at
// run time, and talk to each other on the wire.
//
// Threading: a Transport and its endpoints may be used from one thread at a time each;
// Publish and Take never throw (vendor errors become Status).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "runtime/messages.h"
#include "runtime/qos.h"
#include "runtime/transport/security.h"

namespace v2v::runtime {

// kInProcess: no DDS — a bus inside this process (runtime/transport/inprocess_transport.cc) for
// unit tests of what sits on the Transport: synchronous delivery in write order to the readers
// of the same domain, topic and partition; KEEP_LAST histories (an overwritten sample counts as
// lost); injectable loss and delay (TransportOptions::in_process); no security, no raw path.
enum class Vendor : uint8_t { kCyclone = 0, kFastDds = 1, kInProcess = 2 };
const char* VendorName(Vendor v);
StatusOr<Vendor> ParseVendor(const std::string& name);  // "cyclone" | "fastdds" | "inprocess"

struct SampleInfo {
  int64_t source_timestamp_ns = 0;  // writer's clock (unix ns), from DDS
  // The writer's id: WriterIdOfGuid of its RTPS GUID, the Writer::Id() it reports on its own
  // side, in either vendor (in-process: the bus's number); 0 when the transport names none.
  uint64_t writer_id = 0;
  // The matched writer's first partition, from discovery ("" when it has none). Under DDS
  // Security the writer's permissions were checked against it (see security.h).
  std::string writer_partition;
};

// A writer's 16-byte RTPS GUID (prefix, then entity id, wire order) as a 64-bit id: FNV-1a,
// never 0. A node names its writers by these ids to the peers that pin them
// (runtime/node/writer_registry.h).
uint64_t WriterIdOfGuid(const uint8_t guid[16]);

struct Received {
  AnyMessage message;
  SampleInfo info;
};

struct EndpointStatus {
  int matched = 0;                // peers currently matched
  uint64_t deadline_missed = 0;   // total
  uint64_t samples_lost = 0;      // reader: total lost (known gaps)
  uint64_t samples_rejected = 0;  // reader: total rejected by resource limits
};

class Writer {
 public:
  virtual ~Writer() = default;
  // kInvalidArgument if the message type does not match the topic; kUnavailable /
  // kInternal with the vendor's code otherwise.
  virtual Status Publish(const AnyMessage& message) = 0;
  virtual EndpointStatus GetStatus() = 0;
  // The writer_id its samples carry at every reader (SampleInfo::writer_id).
  virtual uint64_t Id() const = 0;
};

class Reader {
 public:
  virtual ~Reader() = default;
  // Appends up to `max` samples (valid data only) to `out`; returns how many.
  virtual StatusOr<size_t> Take(std::vector<Received>* out, size_t max = 64) = 0;
  // Blocks until data is available or `timeout_ns` passes; true if data is available.
  virtual bool WaitForData(int64_t timeout_ns) = 0;
  virtual EndpointStatus GetStatus() = 0;
};

// Vendor::kInProcess only: every sample to every reader is dropped with probability `loss` (a
// writer's own seeded RNG) and becomes visible `delay_ns` after it is written.
struct InProcessFaults {
  double loss = 0;
  int64_t delay_ns = 0;
  uint64_t seed = 1;
};

struct TransportOptions {
  int domain_id = 0;
  // Vendor XML (deploy/dds/cyclonedds.xml or fastdds.xml). Empty: the built-in copy of
  // that file (loopback, unicast discovery for >= 16 processes, large buffers).
  std::string config_file;
  // DDS Security: set to authenticate, access-control and encrypt (both vendors read the same
  // files). Not enabled: plain DDS.
  SecurityFiles security;
  InProcessFaults in_process;
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual Vendor vendor() const = 0;
  virtual StatusOr<std::unique_ptr<Writer>> CreateWriter(TopicKind kind, const std::string& topic,
                                                         const QosProfile& qos) = 0;
  virtual StatusOr<std::unique_ptr<Reader>> CreateReader(TopicKind kind, const std::string& topic,
                                                         const QosProfile& qos) = 0;
};

// The factory: one DomainParticipant of the chosen vendor. kUnavailable if the vendor
// cannot start (bad XML, no network interface, security material rejected). Under security,
// CreateWriter/CreateReader fail with kUnavailable where the permissions forbid the topic or
// partition.
StatusOr<std::unique_ptr<Transport>> CreateTransport(Vendor vendor, const TransportOptions& options = {});

}  // namespace v2v::runtime
