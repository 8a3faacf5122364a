#include "runtime/transport/transport.h"

#include "runtime/transport/raw_path.h"
#include "runtime/transport/transport_internal.h"

namespace v2v::runtime {

const char* VendorName(Vendor v) { return v == Vendor::kCyclone ? "cyclone" : "fastdds"; }

StatusOr<Vendor> ParseVendor(const std::string& name) {
  if (name == "cyclone") return Vendor::kCyclone;
  if (name == "fastdds") return Vendor::kFastDds;
  return InvalidArgumentError("unknown DDS vendor '" + name + "' (expected cyclone or fastdds)");
}

StatusOr<std::unique_ptr<Transport>> CreateTransport(Vendor vendor, const TransportOptions& options) {
  return vendor == Vendor::kCyclone ? internal::CreateCycloneTransport(options)
                                    : internal::CreateFastDdsTransport(options);
}

StatusOr<std::unique_ptr<RawFeaturePath>> CreateRawFeaturePath(Vendor vendor, bool writer, const std::string& topic,
                                                               const QosProfile& qos) {
  return vendor == Vendor::kCyclone ? internal::CreateCycloneRaw(writer, topic, qos)
                                    : internal::CreateFastDdsRaw(writer, topic, qos);
}

}  // namespace v2v::runtime
