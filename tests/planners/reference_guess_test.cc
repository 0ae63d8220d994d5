#include "planners/reference_guess.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "env/core/error.h"
#include "planners/ego_rollout.h"
#include "planners/road_tensors.h"
#include "learning/segment_distances.h"
#include "planners/tensor_geometry.h"

namespace imapsim::planners {
namespace {

// A left bend: 10 m straight, then an arc of radius 30 m through 0.6 rad, then straight again.
std::vector<Vec2> left_bend() {
  std::vector<Vec2> p;
  for (double x = -5.0; x < 10.0; x += 1.0) p.push_back({x, 0.0});
  const double r = 30.0, turn = 0.6;
  for (double a = 0.0; a < turn; a += 0.02) p.push_back({10.0 + r * std::sin(a), r * (1.0 - std::cos(a))});
  const Vec2 end{10.0 + r * std::sin(turn), r * (1.0 - std::cos(turn))};
  for (double s = 0.0; s <= 60.0; s += 1.0) p.push_back(end + s * Vec2{std::cos(turn), std::sin(turn)});
  return p;
}

torch::Tensor state(double x, double y, double heading, double v) {
  return torch::tensor({x, y, std::cos(heading), std::sin(heading), v}, torch::kFloat64);
}

TEST(ReferenceGuess, FollowsABendAtTheTargetSpeed) {
  const auto line = left_bend();
  const auto ref = polyline_tensor(line, Se2{}, torch::kFloat64);
  const DynamicsConfig d;
  const auto actions = reference_guess(state(0, 0, 0, 6.0), ref, 50, 8.0, d);
  ASSERT_EQ(actions.sizes(), (std::vector<long>{50, 2}));
  EXPECT_LE(actions.select(1, 0).abs().max().item<double>(), d.max_accel_mps2);
  EXPECT_LE(actions.select(1, 1).abs().max().item<double>(), d.max_yaw_rate_radps);
  const auto states = rollout_ego(state(0, 0, 0, 6.0), actions.unsqueeze(0), d)[0];  // [50, 5]
  const auto off = learning::point_polyline_distance(states.narrow(1, 0, 2).unsqueeze(0), ref)[0];
  EXPECT_LT(off.max().item<double>(), 0.5);                      // on the bend throughout
  EXPECT_GT(actions.select(1, 1).max().item<double>(), 0.1);      // it turned left
  EXPECT_NEAR(states[49][4].item<double>(), 8.0, 0.2);            // at the target speed
  EXPECT_NEAR(std::atan2(states[49][3].item<double>(), states[49][2].item<double>()), 0.6, 0.05);
}

TEST(ReferenceGuess, ReturnsToTheReferenceAndHoldsSpeedWithoutATarget) {
  const std::vector<Vec2> line{{-10.0, 0.0}, {100.0, 0.0}};
  const auto ref = polyline_tensor(line, Se2{}, torch::kFloat64);
  const DynamicsConfig d;
  const auto actions = reference_guess(state(0, 2.0, 0, 10.0), ref, 50, std::nullopt, d);
  const auto states = rollout_ego(state(0, 2.0, 0, 10.0), actions.unsqueeze(0), d)[0];
  EXPECT_LT(std::abs(states[49][1].item<double>()), 0.3);
  EXPECT_NEAR(states[49][4].item<double>(), 10.0, 1e-9);
  EXPECT_LT(actions.select(1, 1).min().item<double>(), 0.0);  // steered right, back to y = 0
}

TEST(ReferenceGuess, RejectsBadShapes) {
  const DynamicsConfig d;
  EXPECT_THROW(reference_guess(torch::zeros({4}), torch::zeros({2, 2}), 10, std::nullopt, d), ContractError);
  EXPECT_THROW(reference_guess(torch::zeros({5}), torch::zeros({1, 2}), 10, std::nullopt, d), ContractError);
  EXPECT_THROW(reference_guess(torch::zeros({5}), torch::zeros({3, 2}), 0, std::nullopt, d), ContractError);
}

}  // namespace
}  // namespace imapsim::planners
