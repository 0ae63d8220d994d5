#include "agents/hard_brake.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "agents/registry.h"
#include "env/core/error.h"
#include "tests/agents/test_world.h"

namespace imapsim {
namespace {

// Brakes at the configured deceleration while moving, ends exactly at 0, never asks for more
// (never reverses), and the speed never goes up or below 0.
TEST(HardBrake, BrakesAtTheConfiguredDecelerationToAStopAndNeverReverses) {
  testing::TestWorld w;
  const int fast = w.add_agent({0, 0}, 0.3, 10.0);
  const int slow = w.add_agent({0, 20}, -1.0, 0.5);
  const int stopped = w.add_agent({0, 40}, 2.0, 0.0);
  ControllerParams p;
  p.set("decel_mps2", 3.0);
  auto c = make_controller("hard_brake", p);
  EXPECT_EQ(c->name(), "hard_brake");
  const std::vector<int> agents{fast, slow, stopped};
  c->reset(w.view(), agents, 1);
  const double dt = w.dynamics.dt_s;
  int steps_to_stop = -1;
  for (int t = 0; t < 60; ++t) {
    std::vector<Action> out(3, Action{9, 9});
    c->act(w.view(), agents, out);
    for (std::size_t k = 0; k < agents.size(); ++k) {
      const double v = w.state(agents[k]).speed_mps;
      EXPECT_LE(out[k].accel_mps2, 0.0) << t;
      EXPECT_GE(out[k].accel_mps2, -3.0 - 1e-12) << t;
      EXPECT_GE(v + dt * out[k].accel_mps2, -1e-12) << "asks to reverse at step " << t;
      if (v >= 3.0 * dt + 1e-9) EXPECT_DOUBLE_EQ(out[k].accel_mps2, -3.0) << t;
      EXPECT_EQ(out[k].yaw_rate_radps, 0.0);  // straight logs
    }
    const double before = w.state(fast).speed_mps;
    w.step(out);
    EXPECT_LE(w.state(fast).speed_mps, before);
    // v - dt * (v / dt) is 0 up to one rounding: "stopped" is below 1e-9 m/s.
    if (steps_to_stop < 0 && w.state(fast).speed_mps < 1e-9) steps_to_stop = t + 1;
  }
  // 10 m/s at 3 m/s^2: 3.33 s, i.e. 34 steps of 0.1 s (the last one partial).
  EXPECT_EQ(steps_to_stop, 34);
  for (int i : agents) EXPECT_NEAR(w.state(i).speed_mps, 0.0, 1e-9);
  // Stopping distance of the Euler unicycle: dt * sum of the speeds before each step.
  double expected = 0.0;
  for (int k = 0; k < 34; ++k) expected += dt * std::max(0.0, 10.0 - 3.0 * dt * k);
  EXPECT_NEAR((w.state(fast).position() - Vec2{0, 0}).norm(), expected, 1e-9);
  EXPECT_NEAR(w.state(fast).heading_rad(), 0.3, 1e-12);
  // Stopped agents stay put with a zero action.
  std::vector<Action> out(3);
  c->act(w.view(), agents, out);
  for (const Action& a : out) {
    EXPECT_NEAR(a.accel_mps2, 0.0, 1e-6);
    EXPECT_EQ(a.yaw_rate_radps, 0.0);
  }
  EXPECT_EQ(out[2], (Action{0.0, 0.0}));  // the one that stood still from the start
}

TEST(HardBrake, FollowsTheCurvatureOfItsLoggedPath) {
  testing::TestWorld w;
  const int a = w.add_agent({0, 0}, 0.0, 5.0);
  // Log: an arc of curvature 0.05 1/m driven at 5 m/s (0.5 m per step) from the start step on.
  auto& track = w.scenario.tracks[static_cast<std::size_t>(a)];
  const int start = w.scenario.current_step;
  for (int k = start; k < w.scenario.num_steps; ++k) {
    const double s = 0.5 * (k - start), phi = 0.05 * s;
    track.heading_rad[static_cast<std::size_t>(k)] = phi;
    track.position_m[static_cast<std::size_t>(k)] = Vec2{std::sin(phi) / 0.05, (1 - std::cos(phi)) / 0.05};
  }
  HardBrakeController c;  // default 4 m/s^2
  EXPECT_EQ(c.decel_mps2(), 4.0);
  const std::vector<int> agents{a};
  c.reset(w.view(), agents, 0);
  std::vector<Action> out(1);
  c.act(w.view(), agents, out);
  EXPECT_DOUBLE_EQ(out[0].accel_mps2, -4.0);
  // Chord length vs arc length: curvature within 1e-3 of 0.05.
  EXPECT_NEAR(out[0].yaw_rate_radps, 5.0 * 0.05, 5.0 * 1e-3);
}

TEST(HardBrake, RejectsANonPositiveDeceleration) {
  for (double d : {0.0, -2.0}) {
    ControllerParams p;
    p.set("decel_mps2", d);
    try {
      make_controller("hard_brake", p);
      FAIL() << d;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("decel_mps2"), std::string::npos) << e.what();
    }
  }
  ControllerParams typo;
  typo.set("decel", 3.0);
  EXPECT_THROW(make_controller("hard_brake", typo), Error);  // unknown key
}

}  // namespace
}  // namespace imapsim
