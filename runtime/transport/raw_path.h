// A vendor-native FeatureFrame path (generated types, vendor API, no conversion), used by
// `v2v bench transport` to measure the overhead of our Transport layer against the raw
// vendor in the same run. Not used by the runtime itself.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"
#include "runtime/transport/transport.h"

namespace v2v::runtime {

class RawFeaturePath {
 public:
  virtual ~RawFeaturePath() = default;
  // Publishes a frame of `bytes` bytes whose header carries seq and the send time.
  virtual Status Publish(uint64_t seq, int64_t send_unix_ns, size_t bytes) = 0;
  // Takes everything available: (seq, send time) per sample.
  virtual size_t Take(std::vector<std::pair<uint64_t, int64_t>>* out) = 0;
  virtual bool WaitForData(int64_t timeout_ns) = 0;
  virtual int Matched() = 0;
};

// `writer` true: a writer endpoint; false: a reader. Same QoS as the runtime's sensor
// stream (reader depth 64) and the same vendor XML.
StatusOr<std::unique_ptr<RawFeaturePath>> CreateRawFeaturePath(Vendor vendor, bool writer, const std::string& topic,
                                                               const QosProfile& qos);

}  // namespace v2v::runtime
