// Fast DDS backend, the v2v kinds: runtime/messages.h <-> the fastddsgen types of
// idl/v2v_messages.idl, field for field. Used by the writer and reader (fastdds_transport.cc)
// and by the CDR codec (fastdds_cdr.cc), so the mapping lives in one place.
#pragma once

#include "runtime/messages.h"
#include "v2v_messages.h"

namespace v2v::runtime::internal {

::v2v::FeatureFrame ToFast(const FeatureFrame& f);
::v2v::LidarFrame ToFast(const LidarFrame& f);
::v2v::DetectionFrame ToFast(const DetectionFrame& f);
::v2v::FleetControl ToFast(const FleetControl& f);

// Sequences are moved out of the generated sample.
FeatureFrame FromFast(::v2v::FeatureFrame&& s);
LidarFrame FromFast(::v2v::LidarFrame&& s);
DetectionFrame FromFast(::v2v::DetectionFrame&& s);
FleetControl FromFast(const ::v2v::FleetControl& s);

}  // namespace v2v::runtime::internal
