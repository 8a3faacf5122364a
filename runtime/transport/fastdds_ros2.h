// Fast DDS backend, the ROS 2 kinds (runtime/ros2_messages.h <-> the fastddsgen types of
// idl/ros2/): the type support, one write and one take per kind.
#pragma once

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "runtime/messages.h"

namespace v2v::runtime::internal {

eprosima::fastdds::dds::TypeSupport FastRos2Type(TopicKind k);
bool FastWriteRos2(eprosima::fastdds::dds::DataWriter* writer, const AnyMessage& m);
// take_next_sample of kind k; on OK with valid data, *out holds the converted sample.
eprosima::fastrtps::types::ReturnCode_t FastTakeRos2(eprosima::fastdds::dds::DataReader* reader, TopicKind k,
                                                      AnyMessage* out, eprosima::fastdds::dds::SampleInfo* info);

}  // namespace v2v::runtime::internal
