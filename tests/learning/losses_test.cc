#include "learning/losses.h"

#include <gtest/gtest.h>

#include <cmath>

namespace imapsim::learning {
namespace {

TEST(Losses, ImitationLossIgnoresInvalidSamples) {
  auto pred = torch::zeros({1, 2, 3, 5});
  pred.select(-1, 2).fill_(1.0);
  auto target = pred.clone();
  target[0][1] = torch::tensor({-10000.0f, -10000.0f, 0.0f, 1.0f, 0.0f});
  auto valid = torch::ones({1, 2, 3});
  valid[0][1].zero_();
  EXPECT_EQ(imitation_loss(pred, target, valid, 1.0, 1.0).item<float>(), 0.0f);
  // Heading error is wrapped: +179 deg vs -179 deg is 2 deg apart, not 358.
  auto p = torch::zeros({1, 1, 1, 5}), t = torch::zeros({1, 1, 1, 5});
  const double a = 179.0 * M_PI / 180.0;
  p[0][0][0][2] = std::cos(a), p[0][0][0][3] = std::sin(a);
  t[0][0][0][2] = std::cos(-a), t[0][0][0][3] = std::sin(-a);
  const double err = 2.0 * M_PI / 180.0;
  EXPECT_NEAR(imitation_loss(p, t, torch::ones({1, 1, 1}), 1.0, 1.0).item<float>(), 0.5 * err * err, 1e-6);
}

}  // namespace
}  // namespace imapsim::learning
