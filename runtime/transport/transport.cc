#include "runtime/transport/transport.h"

#include "runtime/transport/raw_path.h"
#include "runtime/transport/transport_internal.h"

namespace v2v::runtime {

const char* VendorName(Vendor v) {
  switch (v) {
    case Vendor::kCyclone: return "cyclone";
    case Vendor::kFastDds: return "fastdds";
    case Vendor::kInProcess: return "inprocess";
  }
  return "unknown";
}

uint64_t WriterIdOfGuid(const uint8_t guid[16]) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (int i = 0; i < 16; ++i) h = (h ^ guid[i]) * 0x100000001b3ull;
  return h == 0 ? 1 : h;
}

StatusOr<Vendor> ParseVendor(const std::string& name) {
  if (name == "cyclone") return Vendor::kCyclone;
  if (name == "fastdds") return Vendor::kFastDds;
  if (name == "inprocess") return Vendor::kInProcess;
  return InvalidArgumentError("unknown DDS vendor '" + name + "' (expected cyclone or fastdds)");
}

StatusOr<std::unique_ptr<Transport>> CreateTransport(Vendor vendor, const TransportOptions& options) {
  switch (vendor) {
    case Vendor::kCyclone: return internal::CreateCycloneTransport(options);
    case Vendor::kFastDds: return internal::CreateFastDdsTransport(options);
    case Vendor::kInProcess: return internal::CreateInProcessTransport(options);
  }
  return InvalidArgumentError("unknown transport vendor");
}

StatusOr<std::unique_ptr<RawFeaturePath>> CreateRawFeaturePath(Vendor vendor, bool writer, const std::string& topic,
                                                               const QosProfile& qos) {
  switch (vendor) {
    case Vendor::kCyclone: return internal::CreateCycloneRaw(writer, topic, qos);
    case Vendor::kFastDds: return internal::CreateFastDdsRaw(writer, topic, qos);
    case Vendor::kInProcess: break;
  }
  return InvalidArgumentError("no raw vendor path for the in-process transport");
}

}  // namespace v2v::runtime
