// When a replay starts and what it would send, without DDS.
#include <gtest/gtest.h>

#include "runtime/record/dds_replay.h"

namespace v2v::runtime {
namespace {

ReplayLoad Load() {
  ReplayLoad l;
  for (uint64_t t : {2'000'000'000ull, 2'100'000'000ull, 4'000'000'000ull}) {
    ReplaySample s;
    s.log_time_ns = t;
    s.dds_topic = t < 3'000'000'000ull ? "v2v_features" : "v2v_detections";
    l.samples.push_back(s);
  }
  return l;
}

TEST(ReplayPlanTest, TheFirstSampleGoesOutStartInSecondsFromNow) {
  const ReplayLoad l = Load();
  const int64_t now = 1'000'000'000'000;
  // Recorded time 0 is 2 s (at time scale 1) before the first sample, which goes out 3 s from now.
  EXPECT_EQ(ReplayEpochNs(l, 0, 3.0, 1.0, now), now + 1'000'000'000);
  EXPECT_EQ(ReplayEpochNs(l, 0, 3.0, 0.5, now), now - 1'000'000'000) << "half speed: the first sample is 4 wall s after time 0";
  EXPECT_EQ(ReplayEpochNs(l, 77, 3.0, 1.0, now), 77) << "a given epoch wins";
  EXPECT_DOUBLE_EQ(ReplaySpanS(l, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(ReplaySpanS(l, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(ReplaySpanS(ReplayLoad{}, 1.0), 0.0);
  const ReplayReport plan = PlanReplay(l);
  EXPECT_EQ(plan.per_topic.at("v2v_features"), 2u);
  EXPECT_EQ(plan.per_topic.at("v2v_detections"), 1u);
  EXPECT_EQ(plan.published, 0u) << "a plan sends nothing";
}

}  // namespace
}  // namespace v2v::runtime
