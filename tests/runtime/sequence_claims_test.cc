// The first sample of a (sender, seq) wins; copies are duplicates, per sender, within the
// remembered horizon.
#include "runtime/node/sequence_claims.h"

#include <gtest/gtest.h>

namespace v2v::runtime {
namespace {

TEST(SequenceClaimsTest, TheFirstClaimWinsAndEveryCopyIsADuplicate) {
  SequenceClaims c;
  EXPECT_TRUE(c.Claim(5, 10));
  EXPECT_FALSE(c.Claim(5, 10));
  EXPECT_FALSE(c.Claim(5, 10));
  EXPECT_TRUE(c.Claim(6, 10));  // another sender's seq 10 is its own
  EXPECT_TRUE(c.Claim(5, 9));   // older but unseen: the fusion window judges order
  EXPECT_FALSE(c.Claim(5, 9));
  EXPECT_TRUE(c.Claim(5, 0));
  EXPECT_FALSE(c.Claim(5, 0));
}

TEST(SequenceClaimsTest, RemembersAHorizonOfSequenceNumbersPerSender) {
  SequenceClaims c;
  for (uint64_t s = 0; s < 3 * SequenceClaims::kHorizon; ++s) ASSERT_TRUE(c.Claim(1, s)) << s;
  const uint64_t newest = 3 * SequenceClaims::kHorizon - 1;
  EXPECT_FALSE(c.Claim(1, newest));
  EXPECT_FALSE(c.Claim(1, newest - SequenceClaims::kHorizon));  // the oldest still remembered
  // Below the horizon a copy cannot be told from the first: refused, never taken.
  EXPECT_EQ(c.Check(1, newest - SequenceClaims::kHorizon - 1), SequenceClaims::Verdict::kBeyondHorizon);
  EXPECT_FALSE(c.Claim(1, newest - SequenceClaims::kHorizon - 1));
  EXPECT_FALSE(c.Claim(1, newest));
  // A huge forged seq moves the horizon of its claimed sender only.
  EXPECT_TRUE(c.Claim(2, UINT64_MAX));
  EXPECT_FALSE(c.Claim(2, UINT64_MAX));
  EXPECT_TRUE(c.Claim(1, newest + 1));
}

TEST(SequenceClaimsTest, CheckingTakesNothing) {
  SequenceClaims c;
  EXPECT_EQ(c.Check(3, 1), SequenceClaims::Verdict::kFree);
  EXPECT_EQ(c.Check(3, 1), SequenceClaims::Verdict::kFree);  // a sample dropped after Check leaves it free
  EXPECT_TRUE(c.Claim(3, 1));
  EXPECT_EQ(c.Check(3, 1), SequenceClaims::Verdict::kTaken);
}

}  // namespace
}  // namespace v2v::runtime
