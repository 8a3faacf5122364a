// runtime/transport/cdr.h with Fast DDS's serializer (Fast CDR and the fastddsgen types).
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <new>
#include <utility>

#include "runtime/transport/cdr.h"
#include "runtime/transport/fastdds_v2v_types.h"
#include "runtime/transport/v2v_messages_idl.h"

namespace v2v::runtime {
namespace {

namespace cdr = eprosima::fastcdr;

template <typename FastType>
StatusOr<std::vector<uint8_t>> Serialize(const FastType& s) {
  std::vector<uint8_t> out(FastType::getCdrSerializedSize(s) + 4);
  cdr::FastBuffer buffer(reinterpret_cast<char*>(out.data()), out.size());
  cdr::Cdr ser(buffer, cdr::Cdr::LITTLE_ENDIANNESS, cdr::Cdr::DDS_CDR);
  try {
    ser.serialize_encapsulation();
    s.serialize(ser);
  } catch (const cdr::exception::Exception& e) {
    return InternalError(std::string("cdr: serialize: ") + e.what());
  }
  out.resize(ser.getSerializedDataLength());
  return out;
}

template <typename FastType>
StatusOr<AnyMessage> Deserialize(TopicKind kind, const uint8_t* data, size_t size) {
  FastType s;
  // Fast CDR reads through a non-const buffer but does not write to it.
  cdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<uint8_t*>(data)), size);
  cdr::Cdr des(buffer, cdr::Cdr::DEFAULT_ENDIAN, cdr::Cdr::DDS_CDR);
  try {
    des.read_encapsulation();
    s.deserialize(des);  // a sequence's length is checked against the bytes left before it is allocated
  } catch (const cdr::exception::Exception& e) {
    return InvalidArgumentError(std::string("cdr: not a ") + V2vIdlTypeName(kind) +
                                " sample: " + e.what());
  } catch (const std::bad_alloc&) {
    return InvalidArgumentError("cdr: sample too large");
  }
  return AnyMessage(internal::FromFast(std::move(s)));
}

}  // namespace

bool HasV2vCdr(TopicKind kind) { return !IsRos2Kind(kind); }

const char* V2vIdlTypeName(TopicKind kind) {
  switch (kind) {
    case TopicKind::kFeatureFrame: return "v2v::FeatureFrame";
    case TopicKind::kLidarFrame: return "v2v::LidarFrame";
    case TopicKind::kDetectionFrame: return "v2v::DetectionFrame";
    case TopicKind::kFleetControl: return "v2v::FleetControl";
    default: return "";
  }
}

const char* V2vMessagesIdl() { return internal::kV2vMessagesIdl; }

StatusOr<std::vector<uint8_t>> EncodeCdr(const AnyMessage& m) {
  if (const auto* f = std::get_if<FeatureFrame>(&m)) return Serialize(internal::ToFast(*f));
  if (const auto* l = std::get_if<LidarFrame>(&m)) return Serialize(internal::ToFast(*l));
  if (const auto* d = std::get_if<DetectionFrame>(&m)) return Serialize(internal::ToFast(*d));
  if (const auto* c = std::get_if<FleetControl>(&m)) return Serialize(internal::ToFast(*c));
  return InvalidArgumentError("cdr: only the v2v kinds (idl/v2v_messages.idl)");
}

StatusOr<AnyMessage> DecodeCdr(TopicKind kind, const uint8_t* data, size_t size) {
  // Plain CDR, big or little endian (XCDR2 and PL_CDR are not what @final v2v types use).
  if (size < 4 || data[0] != 0 || data[1] > 1) return InvalidArgumentError("cdr: no plain CDR encapsulation header");
  switch (kind) {
    case TopicKind::kFeatureFrame: return Deserialize<::v2v::FeatureFrame>(kind, data, size);
    case TopicKind::kLidarFrame: return Deserialize<::v2v::LidarFrame>(kind, data, size);
    case TopicKind::kDetectionFrame: return Deserialize<::v2v::DetectionFrame>(kind, data, size);
    case TopicKind::kFleetControl: return Deserialize<::v2v::FleetControl>(kind, data, size);
    default: return InvalidArgumentError("cdr: only the v2v kinds (idl/v2v_messages.idl)");
  }
}

}  // namespace v2v::runtime
