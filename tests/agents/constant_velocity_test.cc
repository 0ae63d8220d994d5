#include "agents/constant_velocity.h"

#include <gtest/gtest.h>

#include <vector>

#include "agents/registry.h"
#include "tests/agents/test_world.h"

namespace imapsim {
namespace {

TEST(ConstantVelocity, OutputsZerosAndKeepsSpeedAndHeading) {
  testing::TestWorld w;
  const int a = w.add_agent({1, 2}, 0.7, 6.0);
  const int b = w.add_agent({-5, 0}, -2.0, 0.0);
  ConstantVelocityController c;
  const std::vector<int> agents{a, b};
  c.reset(w.view(), agents, 3);
  for (int t = 0; t < 30; ++t) {
    std::vector<Action> out(2, Action{9, 9});
    c.act(w.view(), agents, out);
    EXPECT_EQ(out[0], (Action{0.0, 0.0}));
    EXPECT_EQ(out[1], (Action{0.0, 0.0}));
    w.step(out);
  }
  EXPECT_DOUBLE_EQ(w.state(a).speed_mps, 6.0);
  EXPECT_NEAR(w.state(a).heading_rad(), 0.7, 1e-12);
  EXPECT_NEAR(w.state(a).x_m, 1 + 30 * 0.1 * 6.0 * std::cos(0.7), 1e-9);
  EXPECT_NEAR(w.state(a).y_m, 2 + 30 * 0.1 * 6.0 * std::sin(0.7), 1e-9);
  EXPECT_EQ(w.state(b).position(), (Vec2{-5, 0}));
}

TEST(ConstantVelocity, YawRateFromTheLastTwoLoggedSteps) {
  testing::TestWorld w;  // reset at log step 10
  const int turning = w.add_agent({0, 0}, 0.15, 5.0);
  const int wrapping = w.add_agent({10, 0}, -3.1, 5.0);
  const int no_history = w.add_agent({20, 0}, 0.0, 5.0);
  w.scenario.tracks[turning].heading_rad[9] = 0.1;
  // Recorded unwrapped headings may jump by 2 pi; the yaw rate must not.
  w.scenario.tracks[wrapping].heading_rad[9] = 3.1;
  w.scenario.tracks[no_history].heading_rad[9] = 1.0;
  w.scenario.tracks[no_history].valid[9] = 0;

  ControllerParams p;
  p.set("yaw_rate_from_history", 1);
  auto c = make_controller("constant_velocity", p);
  const std::vector<int> agents{turning, wrapping, no_history};
  c->reset(w.view(), agents, 0);
  std::vector<Action> out(3);
  c->act(w.view(), agents, out);
  EXPECT_NEAR(out[0].yaw_rate_radps, 0.5, 1e-9);
  EXPECT_NEAR(out[1].yaw_rate_radps, (2 * 3.14159265358979323846 - 6.2) / 0.1, 1e-9);
  EXPECT_EQ(out[2].yaw_rate_radps, 0.0);
  for (const Action& a : out) EXPECT_EQ(a.accel_mps2, 0.0);

  // Off by default: the same world gives zeros.
  ConstantVelocityController plain;
  plain.reset(w.view(), agents, 0);
  plain.act(w.view(), agents, out);
  EXPECT_EQ(out[0].yaw_rate_radps, 0.0);
}

}  // namespace
}  // namespace imapsim
