#include "perception/grid_config.h"

#include <gtest/gtest.h>

namespace v2v::perception {
namespace {

TEST(GridConfigTest, NoSectionGivesTheDefaultGrid) {
  auto g = BevGridFromConfigText(R"({"sim": {}})");
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_TRUE(SameGrid(*g, BevGrid()));
  EXPECT_TRUE(SameGrid(*BevGridFromConfigText(R"({"perception": {}})"), BevGrid()));
}

TEST(GridConfigTest, SectionSelectsTheGridAndRoundTrips) {
  auto g = BevGridFromConfigText(R"({"perception": {"grid": {"cell_m": 0.4, "z_slices": 10, "past_sweeps": 3}}})");
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->cell_m, 0.4);
  EXPECT_EQ(g->Rows(), 500);
  EXPECT_EQ(g->Cols(), 200);
  EXPECT_EQ(g->Channels(), 30);
  auto back = BevGridFromConfigText(R"({"perception": )" + BevGridToConfigJson(*g) + "}");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(SameGrid(*back, *g));
  EXPECT_FALSE(SameGrid(*g, BevGrid()));
}

TEST(GridConfigTest, BadSectionsNameTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"perception": {"grid": {"cell": 0.5}}})", "perception.grid.cell"},
      {R"({"perception": {"net": {}}})", "perception.net"},
      {R"({"perception": {"grid": {"cell_m": "0.5"}}})", "perception.grid.cell_m must be a number"},
      {R"({"perception": {"grid": {"z_slices": 2.5}}})", "perception.grid.z_slices must be an integer"},
      {R"({"perception": {"grid": {"cell_m": 0.3}}})", "divide the region"},   // 200 / 0.3 is not whole
      {R"({"perception": {"grid": {"cell_m": 0.0}}})", "cell_m must be in"},
      {R"({"perception": {"grid": {"z_min": 2, "z_max": 1}}})", "z_min < z_max"},
      {R"({"perception": {"grid": {"past_sweeps": 0}}})", "past_sweeps"},
      {R"({"perception": []})", "perception must be an object"},
      {R"([1, 2])", "not a JSON object"},
  };
  for (const auto& [text, what] : cases) {
    auto g = BevGridFromConfigText(text);
    ASSERT_FALSE(g.ok()) << text;
    EXPECT_EQ(g.status().code(), StatusCode::kInvalidArgument) << text;
    EXPECT_NE(g.status().message().find(what), std::string::npos) << text << " -> " << g.status().message();
  }
}

TEST(GridConfigTest, RecordRoundTripsAndRejectsGarbage) {
  BevGrid g;
  g.cell_m = 0.25;
  g.z_slices = 6;
  auto back = GridFromRecord(GridRecord(g));
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(SameGrid(*back, g));
  EXPECT_EQ(GridFromRecord({1, 2, 3}).status().code(), StatusCode::kDataLoss);
  std::vector<double> r = GridRecord(g);
  r[7] = 2.5;  // z_slices
  EXPECT_EQ(GridFromRecord(r).status().code(), StatusCode::kDataLoss);
  r = GridRecord(g);
  r[4] = std::nan("");
  EXPECT_EQ(GridFromRecord(r).status().code(), StatusCode::kDataLoss);
  EXPECT_NE(DescribeGrid(g).find("0.25 m cells"), std::string::npos);
}

}  // namespace
}  // namespace v2v::perception
