#include "sim/dataset.h"

#include <gtest/gtest.h>

namespace v2v::sim {
namespace {

TEST(DatasetTest, SplitsAreDisjointSeedRanges) {
  const DatasetOptions o;
  const SplitRange* r[3] = {&o.train, &o.val, &o.test};
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) {
      const bool disjoint = r[i]->first_seed + static_cast<uint64_t>(r[i]->count) <= r[j]->first_seed ||
                            r[j]->first_seed + static_cast<uint64_t>(r[j]->count) <= r[i]->first_seed;
      EXPECT_TRUE(disjoint);
    }
  EXPECT_EQ(ParseSplit("val").value(), Split::kVal);
  EXPECT_EQ(ParseSplit("test2").value(), Split::kTest2);
  EXPECT_STREQ(SplitName(Split::kTest2), "test2");
  EXPECT_EQ(SplitSeeds(DatasetOptions(), Split::kTest2).first_seed, 400000u);
  EXPECT_EQ(ParseSplit("training").status().message(), "unknown split 'training' (expected train, val, test or test2)");
}

TEST(DatasetTest, IndexIsDeterministicAndSubsamplesFrames) {
  SimConfig c;
  int calls = 0;
  const DatasetIndex a = BuildIndex(c, Split::kTest, 2, [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 2);
    EXPECT_LE(done, total);
  });
  const DatasetIndex b = BuildIndex(c, Split::kTest, 2);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(a.snippets, 2);
  const size_t per_snippet = static_cast<size_t>((c.NumFrames() - c.dataset.first_frame + c.dataset.frame_stride - 1) /
                                                 c.dataset.frame_stride);
  ASSERT_EQ(a.samples.size(), 2 * per_snippet);
  EXPECT_EQ(IndexToJson(a), IndexToJson(b));
  EXPECT_EQ(a.samples[0].seed, c.dataset.test.first_seed);
  EXPECT_EQ(a.samples[1].frame - a.samples[0].frame, c.dataset.frame_stride);
  for (const Sample& s : a.samples) EXPECT_GT(s.objects_in_region, 0);
}

}  // namespace
}  // namespace v2v::sim
