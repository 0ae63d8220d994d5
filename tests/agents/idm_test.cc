#include "agents/idm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "agents/registry.h"
#include "env/core/error.h"
#include "tests/agents/test_world.h"

namespace imapsim {
namespace {

using testing::lane_line;
using testing::TestWorld;
constexpr double kPi = 3.14159265358979323846;

// Two parallel lanes along +x, 3.7 m apart.
void two_lane_road(TestWorld& w) {
  w.set_lanes({lane_line(0, {-50, 0}, {1000, 0}), lane_line(1, {-50, 3.7}, {1000, 3.7})});
}

IdmController make_idm(double desired_speed_mps) {
  IdmConfig c;
  c.desired_speed_mps = desired_speed_mps;
  return IdmController(c);
}

// Runs `controller` on `agents` for `steps` steps; `script` may set other agents' actions.
template <typename Script>
void run(TestWorld& w, Controller& controller, const std::vector<int>& agents, int steps,
         Script script, const std::function<void(const TestWorld&)>& check = {}) {
  for (int t = 0; t < steps; ++t) {
    std::vector<Action> all(w.now().agents.size());
    std::vector<Action> out(agents.size());
    controller.act(w.view(), agents, out);
    for (std::size_t k = 0; k < agents.size(); ++k) all[static_cast<std::size_t>(agents[k])] = out[k];
    script(w, all);
    w.step(all);
    if (check) check(w);
  }
}
void no_script(TestWorld&, std::vector<Action>&) {}

TEST(Idm, FreeRoadReachesDesiredSpeedInLaneCentre) {
  TestWorld w;
  two_lane_road(w);
  const int a = w.add_agent({0, 0}, 0.0, 5.0);
  const int b = w.add_agent({0, 3.7}, 0.0, 12.0);
  IdmController idm = make_idm(15.0);
  const std::vector<int> agents{a, b};
  idm.reset(w.view(), agents, 0);
  double max_err = 0;
  run(w, idm, agents, 200, no_script, [&](const TestWorld& tw) {
    max_err = std::max(max_err, std::fabs(tw.now().agents[a].y_m - 0.0));
    max_err = std::max(max_err, std::fabs(tw.now().agents[b].y_m - 3.7));
  });
  EXPECT_LT(max_err, 0.2);
  EXPECT_NEAR(w.state(a).speed_mps, 15.0, 0.3);
  EXPECT_NEAR(w.state(b).speed_mps, 15.0, 0.3);
  EXPECT_GT(w.state(a).x_m, 200.0);
  EXPECT_EQ(idm.lane_of(a), 0);
  EXPECT_EQ(idm.lane_of(b), 1);
  EXPECT_EQ(idm.leader_of(a), -1);  // the neighbour in the other lane is not a leader
}

TEST(Idm, ConvergesToTheNearestLaneFromAnOffset) {
  TestWorld w;
  two_lane_road(w);
  const int a = w.add_agent({0, 1.2}, 0.1, 10.0);
  IdmController idm = make_idm(10.0);
  const std::vector<int> agents{a};
  idm.reset(w.view(), agents, 0);
  double overshoot = 0;
  run(w, idm, agents, 100, no_script,
      [&](const TestWorld& tw) { overshoot = std::min(overshoot, tw.now().agents[a].y_m); });
  EXPECT_EQ(idm.lane_of(a), 0);
  EXPECT_LT(std::fabs(w.state(a).y_m), 0.2);
  EXPECT_GT(overshoot, -0.5);
}

TEST(Idm, DesiredSpeedDefaultsToTheLargestLoggedSpeed) {
  TestWorld w;
  two_lane_road(w);
  const int a = w.add_agent({0, 0}, 0.0, 5.0);
  w.scenario.tracks[a].velocity_mps[40] = {12.0, 0.0};
  w.scenario.tracks[a].velocity_mps[50] = {-10000, -10000};  // invalid filler is ignored
  w.scenario.tracks[a].valid[50] = 0;
  const int parked = w.add_agent({0, 3.7}, 0.0, 0.0);
  IdmController idm;
  const std::vector<int> agents{a, parked};
  idm.reset(w.view(), agents, 0);
  EXPECT_DOUBLE_EQ(idm.desired_speed_of(a), 12.0);
  EXPECT_DOUBLE_EQ(idm.desired_speed_of(parked), 0.0);
  run(w, idm, agents, 150, no_script);
  EXPECT_NEAR(w.state(a).speed_mps, 12.0, 0.3);
  // Parked in the log, parked in the simulation.
  EXPECT_EQ(w.state(parked).position(), (Vec2{0, 3.7}));
  EXPECT_EQ(w.state(parked).speed_mps, 0.0);
}

TEST(Idm, StopsBehindAStoppedLeaderWithPositiveGap) {
  TestWorld w;
  two_lane_road(w);
  const int f = w.add_agent({0, 0}, 0.0, 10.0);
  const int l = w.add_agent({60, 0.3}, 0.0, 0.0);  // stopped, slightly off centre
  IdmController idm = make_idm(10.0);
  const std::vector<int> agents{f};
  idm.reset(w.view(), agents, 0);
  double min_gap = 1e9;
  run(w, idm, agents, 300, no_script, [&](const TestWorld& tw) {
    min_gap = std::min(min_gap, tw.now().agents[l].x_m - tw.now().agents[f].x_m - 4.5);
  });
  EXPECT_EQ(idm.leader_of(f), l);
  EXPECT_LT(w.state(f).speed_mps, 0.05);
  const double gap = w.state(l).x_m - w.state(f).x_m - 4.5;
  EXPECT_GT(min_gap, 0.5);
  EXPECT_GT(gap, 0.5);
  EXPECT_LT(gap, 4.0);  // it does drive up to about the minimum gap (2 m)
}

TEST(Idm, AvoidsALeaderBrakingHard) {
  TestWorld w;
  two_lane_road(w);
  const int f = w.add_agent({0, 0}, 0.0, 15.0);
  const int l = w.add_agent({24.5, 0}, 0.0, 15.0);  // 20 m bumper to bumper
  IdmController idm = make_idm(15.0);
  const std::vector<int> agents{f};
  idm.reset(w.view(), agents, 0);
  double min_gap = 1e9;
  run(
      w, idm, agents, 200,
      [&](TestWorld&, std::vector<Action>& all) { all[l] = Action{-4.0, 0.0}; },
      [&](const TestWorld& tw) {
        min_gap = std::min(min_gap, tw.now().agents[l].x_m - tw.now().agents[f].x_m - 4.5);
      });
  EXPECT_EQ(w.state(l).speed_mps, 0.0);
  EXPECT_LT(w.state(f).speed_mps, 0.05);
  EXPECT_GT(min_gap, 0.5);
}

TEST(Idm, PlatoonAtEqualDesiredSpeedsNeverCollides) {
  TestWorld w;
  two_lane_road(w);
  // Four cars, all IDM at 12 m/s desired, starting at different speeds and short gaps.
  const std::vector<int> agents{w.add_agent({0, 0}, 0.0, 14.0), w.add_agent({12, 0}, 0.0, 8.0),
                                w.add_agent({22, 0}, 0.0, 12.0), w.add_agent({40, 0}, 0.0, 3.0)};
  IdmController idm = make_idm(12.0);
  idm.reset(w.view(), agents, 0);
  double min_gap = 1e9;
  run(w, idm, agents, 400, no_script, [&](const TestWorld& tw) {
    for (std::size_t k = 0; k + 1 < agents.size(); ++k)
      min_gap = std::min(min_gap, tw.now().agents[agents[k + 1]].x_m -
                                      tw.now().agents[agents[k]].x_m - 4.5);
  });
  EXPECT_GT(min_gap, 0.5);
  // The head car reaches v0; IDM followers approach it only as their gaps grow without bound.
  EXPECT_NEAR(w.state(agents.back()).speed_mps, 12.0, 0.3);
  for (int a : agents) {
    EXPECT_GT(w.state(a).speed_mps, 10.0);
    EXPECT_LT(w.state(a).speed_mps, 12.0 + 1e-9);
  }
}

// A lane made of a straight approach, a quarter circle of radius r turning left, and a straight
// exit (one polyline, points every ~0.5 m).
Polyline curved_lane(double r) {
  Polyline line = lane_line(0, {-30, 0}, {0, 0});
  const int n = static_cast<int>(std::ceil(0.5 * kPi * r / 0.5));
  for (int k = 1; k <= n; ++k) {
    const double th = 0.5 * kPi * k / n;
    line.points_m.push_back({r * std::sin(th), r - r * std::cos(th)});
  }
  Polyline exit = lane_line(0, {r, r}, {r, r + 200});
  line.points_m.insert(line.points_m.end(), exit.points_m.begin() + 1, exit.points_m.end());
  return line;
}

TEST(Idm, FollowsAQuarterCircle) {
  TestWorld w;
  const double r = 25.0;
  w.set_lanes({curved_lane(r)});
  const int a = w.add_agent({-25, 0}, 0.0, 8.0);
  IdmController idm = make_idm(8.0);
  const std::vector<int> agents{a};
  idm.reset(w.view(), agents, 0);
  double max_err = 0;
  run(w, idm, agents, 120, no_script, [&](const TestWorld& tw) {
    max_err = std::max(max_err, tw.scenario.road_graph.project(0, tw.now().agents[a].position()).distance_m);
  });
  EXPECT_LT(max_err, 0.5);
  EXPECT_GT(w.state(a).y_m, r + 10);  // went round the bend and up the exit
  EXPECT_NEAR(w.state(a).heading_rad(), 0.5 * kPi, 0.05);
}

// Lane 0 ends at x = 50; lane 1 continues 20 degrees left from a point 0.3 m away. Distractors
// start at the same place: a sharper fork (lane 2), one going back (lane 3), one parallel in
// the next lane over (lane 4), and one beginning far away in the same direction (lane 5).
void forked_road(TestWorld& w) {
  const double th = 20 * kPi / 180;
  const Vec2 join{50.2, 0.2};
  w.set_lanes({lane_line(0, {0, 0}, {50, 0}),
               lane_line(1, join, join + 80.0 * Vec2{std::cos(th), std::sin(th)}),
               lane_line(2, {50, 0}, Vec2{50, 0} + 80.0 * Vec2{std::cos(0.6), std::sin(0.6)}),
               lane_line(3, {50, 0}, {0, -0.5}),
               lane_line(4, {50, 3.7}, {150, 3.7}),
               lane_line(5, {60, 0}, {200, 0})});
}

TEST(Idm, ContinuesOnTheLaneStartingWhereItsLaneEnds) {
  TestWorld w;
  forked_road(w);
  const int a = w.add_agent({5, 0}, 0.0, 10.0);
  IdmController idm = make_idm(10.0);
  const std::vector<int> agents{a};
  idm.reset(w.view(), agents, 0);
  EXPECT_EQ(idm.lane_of(a), 0);
  std::vector<int> lanes_seen;
  double max_err = 0;
  run(w, idm, agents, 90, no_script, [&](const TestWorld& tw) {
    const auto lane = idm.lane_of(a);
    ASSERT_TRUE(lane.has_value());
    if (lanes_seen.empty() || lanes_seen.back() != *lane) lanes_seen.push_back(*lane);
    if (*lane == 1 && tw.now().agents[a].x_m > 70)  // settled after the kink
      max_err = std::max(max_err, tw.scenario.road_graph.project(1, tw.now().agents[a].position()).distance_m);
  });
  EXPECT_EQ(lanes_seen, (std::vector<int>{0, 1}));
  EXPECT_LT(max_err, 0.3);
  EXPECT_NEAR(w.state(a).heading_rad(), 20 * kPi / 180, 0.03);
}

TEST(Idm, BrakesForALeaderOnTheNextLane) {
  TestWorld w;
  forked_road(w);
  const int f = w.add_agent({5, 0}, 0.0, 10.0);
  const double th = 20 * kPi / 180;
  const Vec2 stop = Vec2{50.2, 0.2} + 15.0 * Vec2{std::cos(th), std::sin(th)};
  const int l = w.add_agent(stop, th, 0.0);
  IdmController idm = make_idm(10.0);
  const std::vector<int> agents{f};
  idm.reset(w.view(), agents, 0);
  double min_dist = 1e9;
  run(w, idm, agents, 200, no_script, [&](const TestWorld& tw) {
    min_dist = std::min(min_dist, (tw.now().agents[l].position() - tw.now().agents[f].position()).norm());
  });
  EXPECT_EQ(idm.leader_of(f), l);
  EXPECT_LT(w.state(f).speed_mps, 0.05);
  EXPECT_GT(min_dist, 4.5 + 0.5);
}

TEST(Idm, SlowsForASharpCornerAndStaysOnIt) {
  TestWorld w;
  const double r = 8.0;
  w.set_lanes({curved_lane(r)});
  const int a = w.add_agent({-29, 0}, 0.0, 15.0);
  IdmController idm = make_idm(15.0);
  const std::vector<int> agents{a};
  idm.reset(w.view(), agents, 0);
  double max_err = 0, max_corner_speed = 0, max_yaw = 0;
  run(w, idm, agents, 150, no_script, [&](const TestWorld& tw) {
    const AgentState& s = tw.now().agents[a];
    max_err = std::max(max_err, tw.scenario.road_graph.project(0, s.position()).distance_m);
    if (s.x_m > 0.5 && s.y_m < r - 0.5) max_corner_speed = std::max(max_corner_speed, s.speed_mps);
  });
  for (std::size_t t = 1; t < w.history.size(); ++t)
    max_yaw = std::max(max_yaw, std::fabs(wrap_angle(w.history[t].agents[a].heading_rad() -
                                                     w.history[t - 1].agents[a].heading_rad())) / 0.1);
  // v^2 / r <= 3 m/s^2 gives 4.9 m/s; without the corner limit it would enter at 15 m/s and
  // the 1 rad/s yaw-rate bound would throw it off the lane.
  EXPECT_LT(max_corner_speed, 5.5);
  EXPECT_LT(max_err, 0.5);
  EXPECT_LT(max_yaw, 0.95);
  EXPECT_GT(w.state(a).y_m, r + 20);
  EXPECT_GT(w.state(a).speed_mps, 10.0);  // and speeds up again on the exit
}

TEST(Idm, LaneChoiceFollowsTheAgentsTurnWhereLanesOverlap) {
  // A straight lane and a lane turning left (radius 15 m) share their first 5 m.
  auto world = [](double yaw_rate_radps) {
    TestWorld w;
    Polyline straight = lane_line(0, {-5, 0}, {100, 0});
    Polyline turn = lane_line(1, {-5, 0}, {0, 0});
    const double r = 15.0;
    for (int k = 1; k <= 48; ++k) {
      const double th = 0.5 * kPi * k / 48;
      turn.points_m.push_back({r * std::sin(th), r - r * std::cos(th)});
    }
    w.set_lanes({straight, turn});
    const int a = w.add_agent({-3, 0.05}, 0.0, 6.0);
    w.scenario.tracks[a].heading_rad[9] = -yaw_rate_radps * 0.1;  // heading now is 0
    return w;
  };
  for (const auto& [yaw_rate, lane] : {std::pair{0.0, 0}, std::pair{0.4, 1}}) {
    TestWorld w = world(yaw_rate);
    IdmController idm = make_idm(6.0);
    const std::vector<int> agents{0};
    idm.reset(w.view(), agents, 0);
    EXPECT_EQ(idm.lane_of(0), lane) << "yaw rate " << yaw_rate;
  }
}

TEST(Idm, DoesNotJoinALaneBesideOrBehindItsLaneEnd) {
  TestWorld w;
  // Lane 0 ends at x = 50. Lane 1 starts 3 m to its left and 1 m behind (the next lane over,
  // a real case in WOMD); lane 2 starts 1 m behind the end on the same line.
  w.set_lanes({lane_line(0, {0, 0}, {50, 0}), lane_line(1, {49, 3}, {150, 3}),
               lane_line(2, {49, 0}, {49.5, -20})});
  const int a = w.add_agent({30, 0}, 0.0, 10.0);
  IdmController idm = make_idm(10.0);
  const std::vector<int> agents{a};
  idm.reset(w.view(), agents, 0);
  double max_abs_y = 0;
  run(w, idm, agents, 60, no_script,
      [&](const TestWorld& tw) { max_abs_y = std::max(max_abs_y, std::fabs(tw.now().agents[a].y_m)); });
  EXPECT_GT(w.state(a).x_m, 80.0);
  EXPECT_FALSE(idm.lane_of(a).has_value());  // past the end of its last lane, going straight
  EXPECT_LT(max_abs_y, 0.05);
}

TEST(Idm, WithoutALaneKeepsHeadingAndSpeedButBrakesForWhatIsAhead) {
  TestWorld w;  // no road graph at all
  const double th = 0.5;
  const int free = w.add_agent({0, 0}, th, 7.0);
  const int blocked = w.add_agent({0, 20}, th, 7.0);
  const int obstacle = w.add_agent(Vec2{0, 20} + 40.0 * Vec2{std::cos(th), std::sin(th)}, 2.0, 0.0);
  IdmController idm;  // desired speed unset: fallback agents keep their reset speed
  const std::vector<int> agents{free, blocked};
  idm.reset(w.view(), agents, 0);
  EXPECT_FALSE(idm.lane_of(free).has_value());
  run(w, idm, agents, 200, no_script);
  EXPECT_DOUBLE_EQ(w.state(free).speed_mps, 7.0);
  EXPECT_NEAR(w.state(free).heading_rad(), th, 1e-12);
  EXPECT_EQ(idm.leader_of(blocked), obstacle);
  EXPECT_LT(w.state(blocked).speed_mps, 0.05);
  EXPECT_GT((w.state(obstacle).position() - w.state(blocked).position()).norm(), 2.25 + 1.0);
}

TEST(Idm, IgnoresLanesAgainstItsHeadingAndPedestrians) {
  TestWorld w;
  two_lane_road(w);
  const int wrong_way = w.add_agent({0, 0}, kPi, 5.0);
  const int walker = w.add_agent({10, 3.7}, 0.0, 1.4, 0.5, 0.5, AgentType::kPedestrian);
  IdmController idm;
  const std::vector<int> agents{wrong_way, walker};
  idm.reset(w.view(), agents, 0);
  EXPECT_FALSE(idm.lane_of(wrong_way).has_value());
  EXPECT_FALSE(idm.lane_of(walker).has_value());
  std::vector<Action> out(2);
  idm.act(w.view(), agents, out);
  EXPECT_EQ(out[0], (Action{0.0, 0.0}));
  EXPECT_EQ(out[1], (Action{0.0, 0.0}));
}

TEST(Idm, AgentAppearingLaterIsPickedUpAtItsFirstAct) {
  TestWorld w;
  two_lane_road(w);
  const int a = w.add_agent({0, 0}, 0.0, 10.0);
  w.history.back().present[a] = 0;
  IdmController idm = make_idm(10.0);
  const std::vector<int> agents{a};
  idm.reset(w.view(), agents, 0);
  EXPECT_FALSE(idm.lane_of(a).has_value());
  w.history.back().present[a] = 1;
  std::vector<Action> out(1);
  idm.act(w.view(), agents, out);
  EXPECT_EQ(idm.lane_of(a), 0);
}

TEST(Idm, ActBeforeResetIsAContractError) {
  TestWorld w;
  w.add_agent({0, 0}, 0.0, 10.0);
  IdmController idm;
  std::vector<Action> out(1);
  const std::vector<int> agents{0};
  EXPECT_THROW(idm.act(w.view(), agents, out), ContractError);
}

TEST(Idm, ACopyMidEpisodeContinuesExactlyLikeTheOriginal) {
  TestWorld w;
  forked_road(w);
  const std::vector<int> agents{w.add_agent({5, 0}, 0.0, 8.0), w.add_agent({25, 0.2}, 0.0, 4.0)};
  IdmController idm = make_idm(10.0);
  idm.reset(w.view(), agents, 0);
  run(w, idm, agents, 30, no_script);
  IdmController copy = idm;  // the planner's clone
  std::vector<Action> a(2), b(2);
  for (int t = 0; t < 40; ++t) {
    idm.act(w.view(), agents, a);
    copy.act(w.view(), agents, b);
    ASSERT_EQ(a, b) << "step " << t;
    std::vector<Action> all(2);
    all[agents[0]] = a[0];
    all[agents[1]] = a[1];
    w.step(all);
  }
  EXPECT_EQ(copy.lane_of(agents[0]), idm.lane_of(agents[0]));
}

TEST(Idm, SameInputsGiveBitIdenticalRollouts) {
  auto rollout = [] {
    TestWorld w;
    forked_road(w);
    std::vector<int> agents;
    for (int k = 0; k < 6; ++k) agents.push_back(w.add_agent({2.0 + 9.0 * k, 0.1 * k}, 0.01 * k, 4.0 + k));
    auto idm = make_controller("idm");
    idm->reset(w.view(), agents, 0);
    run(w, *idm, agents, 300, no_script);
    return w.history;
  };
  const auto h1 = rollout(), h2 = rollout();
  ASSERT_EQ(h1.size(), h2.size());
  for (std::size_t t = 0; t < h1.size(); ++t) ASSERT_EQ(h1[t].agents, h2[t].agents) << "step " << t;
  // and the rollout is not trivially static
  EXPECT_GT((h1.back().agents[0].position() - h1.front().agents[0].position()).norm(), 50.0);
}

}  // namespace
}  // namespace imapsim
