// Cyclone DDS backend, the ROS 2 kinds (runtime/ros2_messages.h <-> the idlc types of
// idl/ros2/): the descriptor, one write and one conversion of a taken sample per kind.
#pragma once

#include <dds/dds.h>

#include "runtime/messages.h"

namespace v2v::runtime::internal {

const dds_topic_descriptor_t* CycloneRos2Descriptor(TopicKind k);
dds_return_t CycloneWriteRos2(dds_entity_t writer, const AnyMessage& m);
AnyMessage CycloneRos2FromSample(TopicKind k, const void* sample);

}  // namespace v2v::runtime::internal
