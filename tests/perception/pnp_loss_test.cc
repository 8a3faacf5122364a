// The detection loss's IoU-aware score (issue 22): the IoU it targets, against boxes whose
// overlap is known by hand, and the quality focal loss it trains with.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "perception/pnp_net.h"

namespace v2v::perception {
namespace {

// One cell's box planes (targets.h's encoding): centre offset in cells, log length / width,
// sin / cos of the heading.
torch::Tensor Box(double dx, double dy, double length, double width, double heading) {
  return torch::tensor({dx, dy, std::log(length), std::log(width), std::sin(heading), std::cos(heading)}, torch::kFloat32)
      .view({1, 6, 1, 1});
}
double Iou(const torch::Tensor& predicted, const torch::Tensor& target, double cell_m = 2.0) {
  return PredictedBoxIou(predicted, target, cell_m).item<double>();
}

TEST(PredictedBoxIou, MatchesOverlapsWorkedOutByHand) {
  const torch::Tensor car = Box(0.1, -0.2, 4.0, 2.0, 0.7);
  EXPECT_NEAR(Iou(car, car), 1.0, 1e-5);
  // 1 m along the car's length (cells are 2 m): overlap 3 x 2 of union 4 x 2 + 4 x 2 - 6.
  const double along = 1.0 / 2.0;  // 1 m in 2 m cells
  EXPECT_NEAR(Iou(Box(0.1 + along * std::cos(0.7), -0.2 + along * std::sin(0.7), 4.0, 2.0, 0.7), car), 6.0 / 10.0, 1e-4);
  // 1 m across it: overlap 4 x 1 of 8 + 8 - 4.
  EXPECT_NEAR(Iou(Box(0.1 - along * std::sin(0.7), -0.2 + along * std::cos(0.7), 4.0, 2.0, 0.7), car), 4.0 / 12.0, 1e-4);
  // Half the width, same centre: 4 / 8.
  EXPECT_NEAR(Iou(Box(0.1, -0.2, 4.0, 1.0, 0.7), car), 0.5, 1e-4);
  // The heading error scales it by its cosine, and a box across the car scores 0.
  EXPECT_NEAR(Iou(Box(0.1, -0.2, 4.0, 2.0, 0.7 + 0.3), car), std::cos(0.3), 1e-4);
  EXPECT_NEAR(Iou(Box(0.1, -0.2, 4.0, 2.0, 0.7 + M_PI), car), 0.0, 1e-6);
  EXPECT_NEAR(Iou(Box(3.0, 0.0, 4.0, 2.0, 0.7), car), 0.0, 1e-6) << "6 m away";
  // A cell with no target (zero planes) and a broken prediction give 0, never NaN.
  EXPECT_EQ(Iou(car, torch::zeros({1, 6, 1, 1})), 0.0);
  EXPECT_EQ(Iou(torch::full({1, 6, 1, 1}, std::nan("")), car), 0.0);
}

// The quality focal loss is smallest where the score equals its box's IoU, and the box and
// forecast terms do not change with it.
TEST(PnpLoss, IouAwareScoreIsLeastAtTheBoxsIou) {
  const torch::Tensor target = Box(0.0, 0.0, 4.0, 2.0, 0.0);
  const torch::Tensor predicted = Box(0.0, 0.0, 4.0, 1.0, 0.0);  // IoU 0.5
  const torch::Tensor cls = torch::ones({1, 1, 1, 1});
  const torch::Tensor fcst = torch::zeros({1, 12, 1, 1});
  auto loss_at = [&](double score) {
    HeadOutput out;
    out.score_logits = torch::full({1, 1, 1, 1}, std::log(score / (1 - score)));
    out.box = predicted;
    out.forecast = fcst;
    return PnpLoss(out, cls, target, fcst, 1.0, 2.0);
  };
  const double at_iou = loss_at(0.5).cls.item<double>();
  EXPECT_LT(at_iou, loss_at(0.3).cls.item<double>());
  EXPECT_LT(at_iou, loss_at(0.7).cls.item<double>());
  EXPECT_LT(at_iou, loss_at(0.95).cls.item<double>()) << "a confident score on a half-right box costs";
  EXPECT_EQ(loss_at(0.3).box.item<double>(), loss_at(0.95).box.item<double>());
  // Without it, the plain focal loss wants the score at 1 for any positive.
  HeadOutput out;
  out.score_logits = torch::full({1, 1, 1, 1}, std::log(0.95 / 0.05));
  out.box = predicted;
  out.forecast = fcst;
  EXPECT_LT(PnpLoss(out, cls, target, fcst).cls.item<double>(),
            [&] {
              HeadOutput o2 = out;
              o2.score_logits = torch::zeros({1, 1, 1, 1});
              return PnpLoss(o2, cls, target, fcst).cls.item<double>();
            }());
}

}  // namespace
}  // namespace v2v::perception
