#include "sim/sdv_selection.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace v2v::sim {
namespace {

TEST(SdvSelectionTest, CandidatesAreExactlyTheMovingVehiclesWithin70m) {
  const Scene s = GenerateScene(SimConfig(), 41);
  for (int frame : {0, 120, 249}) {
    const std::vector<int> cands = CandidatesAt(s, frame);
    const Eigen::Vector2d ego =
        s.actors[static_cast<size_t>(s.recording_actor)].track.PoseAt(s.FrameTime(frame)).translation();
    for (const Actor& a : s.actors) {
      const double d = (a.track.PoseAt(s.FrameTime(frame)).translation() - ego).norm();
      const bool in = std::find(cands.begin(), cands.end(), a.id) != cands.end();
      const bool want = !a.parked && a.id != s.recording_actor && d <= 70.0;
      EXPECT_EQ(in, want) << "actor " << a.id << " at " << d << " m, parked " << a.parked;
    }
    EXPECT_FALSE(cands.empty());
  }
}

TEST(SdvSelectionTest, ShareAndCapAndDeterminism) {
  const Scene s = GenerateScene(SimConfig(), 42);
  const size_t n = CandidatesAt(s, 10).size();
  ASSERT_GE(n, 4u);
  const std::vector<int> all = SelectSdvs(s, 10, 1.0);
  EXPECT_EQ(all.size(), n + 1);
  EXPECT_EQ(all.front(), s.recording_actor);
  const std::vector<int> half = SelectSdvs(s, 10, 0.5);
  EXPECT_EQ(half.size(), static_cast<size_t>(std::lround(0.5 * n)) + 1);
  EXPECT_EQ(half, SelectSdvs(s, 10, 0.5));
  EXPECT_EQ(SelectSdvs(s, 10, 1.0, 2).size(), 3u);
  EXPECT_EQ(SelectSdvs(s, 10, 0.0).size(), 1u);
}

TEST(SdvSelectionTest, NearestSdvsAreTheRecordingVehicleThenCandidatesByDistance) {
  const Scene s = GenerateScene(SimConfig(), 43);
  const int frame = 20;
  const std::vector<int> cands = CandidatesAt(s, frame);
  ASSERT_GE(cands.size(), 3u);
  const Eigen::Vector2d ego = s.actors[static_cast<size_t>(s.recording_actor)].track.PoseAt(s.FrameTime(frame)).translation();
  auto distance = [&](int a) { return (s.actors[static_cast<size_t>(a)].track.PoseAt(s.FrameTime(frame)).translation() - ego).norm(); };
  const std::vector<int> three = NearestSdvs(s, frame, 3);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_EQ(three[0], s.recording_actor);
  EXPECT_LE(distance(three[1]), distance(three[2]));
  for (int c : cands)  // no candidate left out is nearer than the farthest one taken
    if (std::find(three.begin(), three.end(), c) == three.end()) EXPECT_GE(distance(c), distance(three[2])) << c;
  EXPECT_EQ(NearestSdvs(s, frame, 1), std::vector<int>{s.recording_actor});
  EXPECT_EQ(NearestSdvs(s, frame, 1000).size(), cands.size() + 1) << "at most every candidate in range";
}

}  // namespace
}  // namespace v2v::sim
