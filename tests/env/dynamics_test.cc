#include "env/dynamics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace imapsim {
namespace {

TEST(Dynamics, StraightLineAtConstantSpeed) {
  DynamicsConfig c;
  AgentState s = AgentState::from_pose({1.0, 2.0}, 0.0, 10.0);
  for (int k = 0; k < 10; ++k) s = step_unicycle(s, {}, c);
  EXPECT_NEAR(s.x_m, 11.0, 1e-12);
  EXPECT_NEAR(s.y_m, 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.speed_mps, 10.0);
}

TEST(Dynamics, EulerUsesStateBeforeTheUpdate) {
  DynamicsConfig c;
  const AgentState s = AgentState::from_pose({0, 0}, 0.0, 2.0);
  const AgentState n = step_unicycle(s, {3.0, 0.5}, c);
  EXPECT_NEAR(n.x_m, 0.2, 1e-12);  // old speed, old heading
  EXPECT_NEAR(n.y_m, 0.0, 1e-12);
  EXPECT_NEAR(n.speed_mps, 2.3, 1e-12);
  EXPECT_NEAR(n.heading_rad(), 0.05, 1e-12);
  EXPECT_NEAR(n.cos_heading * n.cos_heading + n.sin_heading * n.sin_heading, 1.0, 1e-15);
}

TEST(Dynamics, SpeedNeverNegative) {
  DynamicsConfig c;
  AgentState s = AgentState::from_pose({0, 0}, 1.0, 0.2);
  s = step_unicycle(s, {-5.0, 0.0}, c);
  EXPECT_EQ(s.speed_mps, 0.0);
}

TEST(Dynamics, ClipActionReportsClipping) {
  DynamicsConfig c;
  Action a{7.0, -2.0};
  EXPECT_TRUE(clip_action(a, c));
  EXPECT_EQ(a.accel_mps2, 5.0);
  EXPECT_EQ(a.yaw_rate_radps, -1.0);
  Action b{1.0, 0.5};
  EXPECT_FALSE(clip_action(b, c));
  EXPECT_EQ(b, (Action{1.0, 0.5}));
}

TEST(Dynamics, FullCircleAtMaxYawRate) {
  DynamicsConfig c;
  AgentState s = AgentState::from_pose({0, 0}, 0.0, 0.0);
  const int steps = static_cast<int>(std::round(2 * M_PI / (c.max_yaw_rate_radps * c.dt_s)));
  for (int k = 0; k < steps; ++k) s = step_unicycle(s, {0.0, 1.0}, c);
  EXPECT_NEAR(wrap_angle(s.heading_rad()), wrap_angle(steps * 0.1), 1e-9);
}

}  // namespace
}  // namespace imapsim
