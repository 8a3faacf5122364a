// Settings (core/setting.h) and their JSON form (core/setting_json.h): every field type
// round-trips, wrong types and unknown keys are refused by name, ranges and checks name the key.
#include "core/setting.h"

#include <gtest/gtest.h>

#include "core/setting_json.h"

namespace v2v {
namespace {

struct Options {
  bool flag = false;
  int count = 3;
  uint32_t id = 7;
  uint64_t seed = 1;
  int64_t epoch = -5;
  float gain = 0.5f;
  double rate = 2.0;
  std::string name = "a";
  std::vector<uint32_t> ids = {1, 2};
  std::vector<std::string> faults;
  std::vector<double> levels = {0.5};
  std::vector<std::string> kinds = {"a"};
};

std::string NoSpaces(const std::string& v) { return v.find(' ') == std::string::npos ? "" : "no spaces, got '" + v + "'"; }

std::vector<Setting> SettingsOf(Options& o) {
  return {Setting("flag", "--flag", "a flag", &o.flag),
          Setting("count", "--count", "a count", &o.count).Range(1, 10),
          Setting("id", "--id", "an id", &o.id),
          Setting("seed", "--seed", "a seed", &o.seed),
          Setting("epoch", "--epoch", "0: now", &o.epoch).Unset(0),
          Setting("gain", "--gain", "a gain", &o.gain).Range(0, 1),
          Setting("rate", "--rate", "a rate", &o.rate).Range(0.5, 4).Unset(-1),
          Setting("name", "--name", "a name", &o.name).Checked(NoSpaces),
          Setting("ids", "--ids", "ids", &o.ids),
          Setting("faults", "--fault", "faults", &o.faults),
          Setting("levels", "--levels", "levels", &o.levels).Range(0, 1),
          Setting("kinds", "--kinds", "kinds", &o.kinds).OneOf({"a", "b"})};
}

TEST(SettingTest, EveryFieldTypeRoundTripsThroughJson) {
  Options o;
  o.flag = true;
  o.count = 9;
  o.id = 4000000000u;
  o.seed = 18000000000000000000ull;
  o.epoch = -1'800'000'000'000'000'000ll;
  o.gain = 0.25f;
  o.rate = 3.5;
  o.name = "b_c";
  o.ids = {};
  o.faults = {"1:2", "3:4:5"};
  o.levels = {0.25, 1};
  o.kinds = {};
  const nlohmann::ordered_json j = SettingsToJson(SettingsOf(o));
  Options back;
  ASSERT_TRUE(ReadSettings(nlohmann::json::parse(j.dump()), "test", "", SettingsOf(back)).ok());
  EXPECT_EQ(SettingsToJson(SettingsOf(back)), j);
  EXPECT_EQ(back.seed, o.seed);
  EXPECT_EQ(back.epoch, o.epoch);
  EXPECT_EQ(back.faults, o.faults);
  EXPECT_TRUE(back.ids.empty());
  EXPECT_EQ(j.begin().key(), "flag") << "written in declaration order";
}

TEST(SettingTest, WrongTypesAndUnknownKeysAreRefusedByName) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"count": 2.5})", "sub.count must be an integer (32 bits), got 2.5"},     {R"({"count": "2"})", "count must be an integer (32 bits), got \"2\""},
      {R"({"id": -1})", "id must be a non-negative integer (32 bits), got -1"},            {R"({"id": 4294967296})", "id must be a non-negative integer (32 bits)"},
      {R"({"flag": 1})", "flag must be true or false, got 1"},         {R"({"ids": [1, -2]})", "ids must be a list, each a non-negative integer (32 bits), got [1,-2]"},
      {R"({"faults": ["a", 3]})", "faults must be a list, each a string"}, {R"({"cout": 2})", "unknown key sub.cout"},
      {R"([])", "sub must be an object"},
  };
  for (const auto& [text, want] : cases) {
    Options o;
    const Options before = o;
    const Status s = ReadSettings(nlohmann::json::parse(text), "test", "sub.", SettingsOf(o));
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_NE(s.message().find(want), std::string::npos) << text << " -> " << s.message();
    EXPECT_EQ(o.ids, before.ids) << "a bad list leaves the field as it was";
  }
  Options o;
  EXPECT_TRUE(ReadSettings(nlohmann::json::parse(R"({"count": 5, "extra": {}})"), "test", "", SettingsOf(o), {"extra"}).ok());
  EXPECT_EQ(o.count, 5);
}

TEST(SettingTest, RangesChecksAndUnsetValues) {
  Options o;
  EXPECT_EQ(FirstSettingError(SettingsOf(o)), "");
  o.count = 11;
  EXPECT_NE(FirstSettingError(SettingsOf(o), "p.").find("p.count must be in [1, 10], got 11"), std::string::npos);
  o.count = 1;
  o.rate = -1;  // not set
  EXPECT_EQ(FirstSettingError(SettingsOf(o)), "");
  o.rate = 0.1;
  EXPECT_NE(FirstSettingError(SettingsOf(o)).find("rate must be in"), std::string::npos);
  o.rate = 1;
  o.name = "a b";
  EXPECT_EQ(FirstSettingError(SettingsOf(o)), "name: no spaces, got 'a b'");
  o.name = "ab";
  o.levels = {0, 1, 1.5};
  EXPECT_EQ(FirstSettingError(SettingsOf(o)), "levels must be in [0, 1], got 1.5") << "each number of a list";
  o.levels = {};
  o.kinds = {"b", "c"};
  EXPECT_EQ(FirstSettingError(SettingsOf(o)), "kinds must be one of a, b, got 'c'") << "each string of a list";
  EXPECT_EQ(OnlySettings(SettingsOf(o), {"gain", "count"}).size(), 2u);
  EXPECT_EQ(OnlySettings(SettingsOf(o), {"gain", "count"})[0].key, std::string("count")) << "in the list's order";
  EXPECT_EQ(WithoutSettings(SettingsOf(o), {"gain"}).size(), SettingsOf(o).size() - 1);
}

}  // namespace
}  // namespace v2v
