#include "learning/nlls.h"

#include <gtest/gtest.h>

#include <cmath>

namespace imapsim::learning {
namespace {

TEST(Nlls, RejoinsAStraightLogFromALateralOffset) {
  DynamicsConfig dyn;
  std::vector<AgentState> log;
  for (int k = 1; k <= 30; ++k) log.push_back(AgentState::from_pose({1.0 * k, 0.0}, 0.0, 10.0));
  const AgentState start = AgentState::from_pose({0.0, 1.0}, 0.1, 9.0);
  const auto fit = nlls_rejoin(start, log, dyn);
  ASSERT_EQ(fit.size(), log.size());
  EXPECT_LT(std::abs(fit.back().y_m), 0.3);
  EXPECT_LT(std::abs(fit.back().x_m - 30.0), 0.5);
  // The fit is a unicycle trajectory with bounded actions.
  AgentState prev = start;
  for (const auto& s : fit) {
    const double dphi = std::atan2(prev.cos_heading * s.sin_heading - prev.sin_heading * s.cos_heading,
                                   prev.cos_heading * s.cos_heading + prev.sin_heading * s.sin_heading);
    EXPECT_LE(std::abs(dphi), dyn.max_yaw_rate_radps * dyn.dt_s + 1e-9);
    EXPECT_LE(std::abs(s.speed_mps - prev.speed_mps), dyn.max_accel_mps2 * dyn.dt_s + 1e-9);
    EXPECT_NEAR(s.x_m, prev.x_m + dyn.dt_s * prev.speed_mps * prev.cos_heading, 1e-9);
    prev = s;
  }
}

}  // namespace
}  // namespace imapsim::learning
