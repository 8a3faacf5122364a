// `v2v plot rate`'s inputs: eval files with a codec are points of their series, files without
// one are reference lines, and a bad input names itself.
#include "perception/rate_plot_inputs.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace v2v::perception {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string p = (std::filesystem::path(::testing::TempDir()) / name).string();
  std::ofstream(p) << text;
  return p;
}

TEST(RatePlotInputsTest, CodecFilesArePointsAndOthersReferences) {
  const std::string a = Write("rate_a.json", R"({"ap70": 61.5, "codec": {"bytes_per_message": 900}})");
  const std::string b = Write("rate_b.json", R"({"ap70": 64.0, "codec": {"bytes_per_message": 2400}})");
  const std::string raw = Write("rate_raw.json", R"({"ap70": 66.0})");
  auto c = RateCurvesOfEvalFiles({"learned:lambda 8=" + a, "learned:lambda 2=" + b, "float32=" + raw}, "ap70");
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->series.size(), 1u);
  EXPECT_EQ(c->series[0].name, "learned");
  ASSERT_EQ(c->series[0].points.size(), 2u);
  EXPECT_DOUBLE_EQ(c->series[0].points[1].bytes, 2400);
  EXPECT_EQ(c->series[0].points[0].label, "lambda 8");
  ASSERT_EQ(c->references.size(), 1u);
  EXPECT_EQ(c->references[0].name, "float32");
  EXPECT_DOUBLE_EQ(c->references[0].accuracy, 66.0);
}

TEST(RatePlotInputsTest, BadInputsAreErrorsNamingThem) {
  const std::string no_metric = Write("rate_nometric.json", R"({"ap50": 1})");
  const std::string not_json = Write("rate_notjson.json", "{");
  const std::string no_bytes = Write("rate_nobytes.json", R"({"ap70": 1, "codec": {}})");
  for (const std::string& in : {std::string("no-equals"), "x=" + no_metric, "x=" + not_json, "x=" + no_bytes, std::string("x=/nonexistent.json")}) {
    auto c = RateCurvesOfEvalFiles({in}, "ap70");
    EXPECT_FALSE(c.ok()) << in;
  }
}

}  // namespace
}  // namespace v2v::perception
