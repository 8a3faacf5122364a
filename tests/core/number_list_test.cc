#include "core/number_list.h"

#include <gtest/gtest.h>

namespace v2v {
namespace {

TEST(NumberListTest, WholeDigitsUpToTheMaximum) {
  EXPECT_EQ(*ParseUnsignedList("30000,300000", 1u << 22, false), (std::vector<uint64_t>{30000, 300000}));
  EXPECT_EQ(*ParseUnsignedList("4,,17,3", 100, true), (std::vector<uint64_t>{4, 17, 3}));
  EXPECT_TRUE(ParseUnsignedList("", 100, true)->empty());
  EXPECT_EQ(*ParseUnsignedList("18446744073709551615", UINT64_MAX, false), (std::vector<uint64_t>{UINT64_MAX}));
  for (const char* bad : {"", "1,", ",1", "1,,2", "x", "-5", "1.5", "1 ", "101", "30000;1", "18446744073709551616"})
    EXPECT_FALSE(ParseUnsignedList(bad, std::string(bad) == "18446744073709551616" ? UINT64_MAX : 100, false).ok()) << bad;
  EXPECT_FALSE(ParseUnsignedList("4,x", 100, true).ok());
}

}  // namespace
}  // namespace v2v
