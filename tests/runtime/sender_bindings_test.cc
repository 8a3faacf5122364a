// SenderBindings: the first accepted writer binds a sender id per topic; another writer is a
// conflict until the bound one has been silent for the release time, then it may rebind.
#include <gtest/gtest.h>

#include "runtime/node/sender_bindings.h"

namespace v2v::runtime {
namespace {

TEST(SenderBindingsTest, TheFirstAcceptedWriterSpeaksForItsIdUntilItFallsSilent) {
  SenderBindings b(1'000'000'000);
  EXPECT_FALSE(b.Conflicts(5, 0, 11, 0)) << "unbound: anyone may be first";
  b.Accepted(5, 0, 11, 0);
  EXPECT_FALSE(b.Conflicts(5, 0, 11, 100));
  EXPECT_TRUE(b.Conflicts(5, 0, 12, 100));
  EXPECT_FALSE(b.Conflicts(5, 1, 12, 100)) << "per topic: another topic's writer is another binding";
  EXPECT_FALSE(b.Conflicts(6, 0, 12, 100)) << "per sender";
  b.Accepted(5, 0, 11, 900'000'000);  // still speaking: the binding is refreshed
  EXPECT_TRUE(b.Conflicts(5, 0, 12, 1'800'000'000));
  EXPECT_FALSE(b.Conflicts(5, 0, 12, 1'900'000'000)) << "silent for the release time";
  b.Accepted(5, 0, 12, 1'900'000'000);
  EXPECT_EQ(b.rebinds(), 1u);
  EXPECT_TRUE(b.Conflicts(5, 0, 11, 1'950'000'000)) << "the old writer is now the stranger";
  // A transport that names no writer (id 0) binds nothing and conflicts with nothing.
  b.Accepted(7, 0, 0, 0);
  EXPECT_FALSE(b.Conflicts(7, 0, 3, 1));
  EXPECT_FALSE(b.Conflicts(5, 0, 0, 1'950'000'000));
}

TEST(SenderBindingsTest, NumbersABoundWriterSkippedAreCountedUnseen) {
  SenderBindings b;
  b.Observe(5, 0, 11, 3);  // unbound: nothing to count against
  b.Accepted(5, 0, 11, 0);
  for (uint64_t seq : {3, 4, 7, 6, 8, 12}) b.Observe(5, 0, 11, seq);
  EXPECT_EQ(b.unseen(), 2u + 3u) << "5 and 6 then 9, 10, 11 skipped (a late 6 is not a new number)";
  b.Observe(5, 0, 99, 40);  // a stranger's numbers are not the sender's
  b.Observe(5, 1, 11, 40);  // another topic: unbound there
  EXPECT_EQ(b.unseen(), 5u);
}

TEST(SenderBindingsTest, APinnedIdIsSpokenForByItsNamedWritersOnlyAndNeverReleased) {
  SenderBindings b(1'000'000'000);
  b.Accepted(5, 0, 99, 0);  // a stranger was first
  EXPECT_TRUE(b.Conflicts(5, 0, 11, 10));
  b.Pin(5, {11, 12});
  EXPECT_TRUE(b.Pinned(5));
  EXPECT_FALSE(b.Pinned(6));
  EXPECT_FALSE(b.Conflicts(5, 0, 11, 20)) << "the pin drops the stranger's first-come binding";
  EXPECT_FALSE(b.Conflicts(5, 1, 12, 20)) << "any named writer, on any topic";
  EXPECT_TRUE(b.Conflicts(5, 0, 99, 20));
  EXPECT_TRUE(b.Conflicts(5, 2, 98, 20)) << "an unbound topic too";
  EXPECT_TRUE(b.Conflicts(5, 0, 99, 50'000'000'000)) << "never released";
  EXPECT_FALSE(b.Conflicts(5, 0, 0, 20)) << "a transport naming no writer: nothing to check";
  // The named writer's numbering is still followed.
  b.Accepted(5, 0, 11, 30);
  for (uint64_t seq : {1, 2, 5}) b.Observe(5, 0, 11, seq);
  EXPECT_EQ(b.unseen(), 2u);
  EXPECT_EQ(b.rebinds(), 0u);
}

}  // namespace
}  // namespace v2v::runtime
