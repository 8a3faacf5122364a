#include "sim/noise.h"

#include <gtest/gtest.h>

#include <cmath>

namespace v2v::sim {
namespace {

TEST(NoiseTest, VonMisesHasTheRequestedSpreadAndMean) {
  Rng rng(5);
  const double sigma = DegToRad(4.0);
  const double kappa = 1.0 / (sigma * sigma);
  double s = 0, c = 0, sq = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double a = SampleVonMises(0.5, kappa, rng);
    s += std::sin(a), c += std::cos(a);
    sq += WrapAngle(a - 0.5) * WrapAngle(a - 0.5);
  }
  EXPECT_NEAR(std::atan2(s, c), 0.5, 0.003);
  EXPECT_NEAR(std::sqrt(sq / n), sigma, 0.03 * sigma);
}

TEST(NoiseTest, PoseNoiseIsGaussianOnPositionAndZeroNoiseIsExact) {
  Rng rng(6);
  const Se2 truth(10, -4, 1.0);
  const Se2 same = NoisyPose(truth, PoseNoiseOptions(), rng);
  EXPECT_EQ(same.x(), truth.x());
  EXPECT_EQ(same.heading(), truth.heading());
  PoseNoiseOptions o;
  o.position_sigma_m = 0.4;
  o.heading_sigma_deg = 4.0;
  double sx = 0, sxx = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double dx = NoisyPose(truth, o, rng).x() - truth.x();
    sx += dx, sxx += dx * dx;
  }
  EXPECT_NEAR(sx / n, 0.0, 0.015);
  EXPECT_NEAR(std::sqrt(sxx / n), 0.4, 0.015);
}

TEST(NoiseTest, ReportedTimeAddsDelay) {
  Rng rng(7);
  TimeNoiseOptions o;
  o.delay_s = 0.05;
  EXPECT_EQ(ReportedSweepStart(SimTime::FromSeconds(1.0), o, rng).ns(), 1'050'000'000);
}

}  // namespace
}  // namespace v2v::sim
