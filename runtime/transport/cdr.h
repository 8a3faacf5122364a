// CDR of the v2v messages: the serialized sample a DDS writer puts on the wire for a
// FeatureFrame, LidarFrame, DetectionFrame or FleetControl (idl/v2v_messages.idl; @final
// structs, so plain CDR / XCDR1, little endian, after the 4-byte encapsulation header
// 00 01 00 00). Both vendors agree on these bytes (they interoperate on them); we make and
// read them with Fast DDS's own serializer (eProsima Fast CDR, the generated types), not by hand.
// For MCAP recordings (`cdr` message encoding, `omgidl` schema) and their replay onto DDS.
//
// DecodeCdr takes untrusted bytes (a file): any malformed input is an error, never a crash
// or an allocation larger than a small multiple of the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"
#include "runtime/messages.h"

namespace v2v::runtime {

// True for the kinds of idl/v2v_messages.idl (not the ROS 2 kinds).
bool HasV2vCdr(TopicKind kind);
// The IDL type name of a v2v kind ("v2v::FeatureFrame"), as the omgidl schema names it.
const char* V2vIdlTypeName(TopicKind kind);
// idl/v2v_messages.idl as this binary was built from: the omgidl schema text of every v2v kind.
const char* V2vMessagesIdl();

// kInvalidArgument for a ROS 2 kind.
StatusOr<std::vector<uint8_t>> EncodeCdr(const AnyMessage& message);
// kInvalidArgument for a ROS 2 kind or bytes that are not a CDR sample of `kind` (short,
// bad encapsulation, a sequence longer than the data, big-endian data is accepted).
StatusOr<AnyMessage> DecodeCdr(TopicKind kind, const uint8_t* data, size_t size);

}  // namespace v2v::runtime
