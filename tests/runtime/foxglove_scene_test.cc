// runtime/record/foxglove_scene.h: the point cloud keeps every k-th point, as float32 x, y, z,
// intensity, base64 in JSON; ground truth boxes stand on the ground with their heading.
#include <gtest/gtest.h>
#include <openssl/evp.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "runtime/record/foxglove_scene.h"

namespace v2v::runtime {
namespace {

TEST(FoxgloveSceneTest, PointCloudKeepsEveryKthPointAsFloat32) {
  std::vector<SensorPoint> points;
  for (int i = 0; i < 10; ++i) points.push_back({1.0f * i, -0.5f * i, 0.25f, 0.1f * i});
  const nlohmann::json j = nlohmann::json::parse(PointCloudJson(1'500'000'000, "vehicle_3", points, 4));
  EXPECT_EQ(j["frame_id"], "vehicle_3");
  EXPECT_EQ(j["timestamp"]["sec"], 1);
  EXPECT_EQ(j["timestamp"]["nsec"], 500'000'000);
  EXPECT_EQ(j["point_stride"], 16);
  ASSERT_EQ(j["fields"].size(), 4u);
  EXPECT_EQ(j["fields"][3]["name"], "intensity");
  EXPECT_EQ(j["fields"][3]["offset"], 12);
  const std::string b64 = j["data"];
  std::vector<unsigned char> raw(b64.size());
  const int n = EVP_DecodeBlock(raw.data(), reinterpret_cast<const unsigned char*>(b64.data()), static_cast<int>(b64.size()));
  ASSERT_EQ(n, 66);  // 4 points of 16 bytes, padded to a multiple of 3 by the decoder
  float v[16];
  std::memcpy(v, raw.data(), sizeof(v));
  for (int k = 0; k < 4; ++k) {  // points 0, 3, 6, 9
    EXPECT_EQ(v[4 * k], 3.0f * k);
    EXPECT_EQ(v[4 * k + 1], -1.5f * k);
    EXPECT_EQ(v[4 * k + 3], 0.1f * static_cast<float>(3 * k));
  }
  // No limit: all of them; none: an empty cloud.
  EXPECT_EQ(nlohmann::json::parse(PointCloudJson(0, "v", points, 0))["data"].get<std::string>().size(), 4u * ((160 + 2) / 3));
  EXPECT_EQ(nlohmann::json::parse(PointCloudJson(0, "v", {}, 100))["data"], "");
}

TEST(FoxgloveSceneTest, GroundTruthBoxesStandOnTheGround) {
  const std::vector<GroundTruthBox> boxes{{RotatedBox{Eigen::Vector2d(5, 1), 4, 2, M_PI / 2}, 1.6, false},
                                          {RotatedBox{Eigen::Vector2d(-8, 0), 4.5, 1.9, 0}, 1.5, true}};
  const nlohmann::json j = nlohmann::json::parse(GroundTruthSceneJson(0, "vehicle_1", boxes, "vehicle_1/ground_truth"));
  const nlohmann::json& cubes = j["entities"][0]["cubes"];
  ASSERT_EQ(cubes.size(), 2u);
  EXPECT_EQ(j["entities"][0]["frame_id"], "vehicle_1");
  EXPECT_DOUBLE_EQ(cubes[0]["pose"]["position"]["z"].get<double>(), 0.8);
  EXPECT_NEAR(cubes[0]["pose"]["orientation"]["z"].get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(cubes[0]["size"]["x"], 4.0);
  EXPECT_NE(cubes[0]["color"], cubes[1]["color"]) << "SDVs apart from the scored objects";
}

}  // namespace
}  // namespace v2v::runtime
