// Reaction training (issue 11): teacher-forced agents and the braking-leader curriculum drawn by
// the dataset, the overlap penalty, the moving-agent weighting and per-agent map segments. The
// local-architecture training run is the IMAP trainer's (tests/agents/imap/trainer_test.cc).
#include <gtest/gtest.h>

#include "env/road_graph.h"
#include "learning/dataset.h"
#include "learning/featurize.h"
#include "learning/losses.h"
#include "learning/training_loop.h"
#include "learning/torch_unicycle.h"
#include "tests/support/tiny_scenes.h"

namespace imapsim::learning {
namespace {

using testing::TinyAgent;
using testing::tiny_scene;

WindowConfig window() { return testing::tiny_window(8, 20); }

// A leader 15 m ahead of the ego in one lane, both at 12 m/s, and a parked car aside; the
// parked car is valid only until step 20 (never forced: it lacks a full future). Window order
// is nearest first: ego 0, parked car 1 (9.4 m away), leader 2.
Scenario following_scene() {
  return tiny_scene({{0, 0, 0, 12}, {15, 0, 0, 12}, {5, 8, 0, 0, 0, 0, AgentType::kVehicle, 0, 20}});
}

TEST(ReactionTraining, ForcesOnlyAgentsWithAFullFutureAndBrakesALeader) {
  WindowDataset d({following_scene()}, window(), 10, 10);
  AugmentConfig aug;
  aug.force_probability = 1.0, aug.force_agent_probability = 1.0, aug.force_ego_probability = 0.0;
  aug.brake_probability = 1.0;
  std::mt19937_64 rng(3);
  const std::size_t idx[] = {0};
  const SceneTensors b = d.batch(idx, &rng, aug);
  ASSERT_TRUE(b.forced.defined());
  EXPECT_EQ(b.forced[0][0].item<float>(), 0.0f);  // the ego: force_ego_probability 0
  EXPECT_EQ(b.forced[0][1].item<float>(), 0.0f);  // the parked car: no full future
  EXPECT_EQ(b.forced[0][2].item<float>(), 1.0f);  // the leader
  // The leader brakes along its (straight) path: speed falls by 2-5 m/s^2, positions slow down.
  const int h = window().history_steps;
  auto lead = b.states[0][2];
  const double v0 = lead[h][kSpeed].item<double>(), v10 = lead[h + 10][kSpeed].item<double>();
  EXPECT_NEAR(v0, 12.0, 1e-4);
  EXPECT_GE(v0 - v10, 2.0 - 1e-4);
  EXPECT_LE(v0 - v10, 5.0 + 1e-4);
  const double moved = lead[h + 10][kX].item<double>() - lead[h][kX].item<double>();
  EXPECT_NEAR(moved, 0.5 * (v0 + v10) * 1.0, 0.05);
  EXPECT_NEAR(lead[h + 10][kY].item<double>(), 0.0, 1e-4);
  // The ego's logged future catches up with the braked leader: those targets are cleared.
  auto ego_valid = b.valid[0][0];
  EXPECT_EQ(ego_valid[h + 1].item<float>(), 1.0f);  // 15 m apart at first
  EXPECT_EQ(ego_valid[h + 20].item<float>(), 0.0f);
  EXPECT_EQ(b.reacting.sum().item<float>(), 0.0f);  // without brake_followers no target is a follower's
  // Without rng (evaluation) nothing is forced.
  EXPECT_FALSE(d.batch(idx).forced.defined());
  EXPECT_FALSE(d.batch(idx).reacting.defined());
}

// brake_followers: the ego 12 m behind the braking leader and a car 14 m behind the ego, all at
// 12 m/s. The leader is the one forced car with a follower, so it brakes; the ego keeps its targets,
// now its logged path driven at the IDM speed behind the leader, and the last car brakes behind
// the ego in turn (forced, so it is an input only).
TEST(ReactionTraining, FollowersOfTheBrakingLeaderGetIdmBrakedTargets) {
  WindowDataset d({tiny_scene({{0, 0, 0, 12}, {12, 0, 0, 12}, {-14, 0, 0, 12}})}, testing::tiny_window(8, 30), 10, 10);
  AugmentConfig aug;
  aug.force_probability = 1.0, aug.force_agent_probability = 1.0, aug.force_ego_probability = 0.0;
  aug.brake_probability = 1.0, aug.brake_followers = true;
  std::mt19937_64 rng(3);
  const std::size_t idx[] = {0};
  const SceneTensors b = d.batch(idx, &rng, aug);
  const int h = 10, steps = d.config().steps();
  auto at = [&](int agent, int k, int field) { return b.states[0][agent][k][field].item<double>(); };
  ASSERT_EQ(b.forced[0][0].item<float>(), 0.0f);
  ASSERT_EQ(b.forced[0][1].item<float>(), 1.0f);
  ASSERT_LT(at(1, steps - 1, kSpeed), 12.0 - 2.0 * 2.9);  // the leader braked (>= 2 m/s^2 for 3 s)
  // The first step by hand: bumper gap 12 - 4.5 = 7.5 m, desired gap 2 + 12 x 1 s (equal speeds),
  // accel 1.5 (1 - (14 / 7.5)^2); travelled with the mean of the two speeds.
  const double v1 = 12.0 + 0.1 * 1.5 * (1.0 - (14.0 / 7.5) * (14.0 / 7.5));
  EXPECT_NEAR(at(0, h + 1, kSpeed), v1, 1e-4);
  EXPECT_NEAR(at(0, h + 1, kX) - at(0, h, kX), 0.05 * (12.0 + v1), 1e-4);
  for (int k = h + 1; k < steps; ++k) {
    EXPECT_EQ(b.valid[0][0][k].item<float>(), 1.0f) << "step " << k;  // a target, not cleared
    EXPECT_LE(at(0, k, kSpeed), at(0, k - 1, kSpeed) + 1e-5) << "step " << k;
    EXPECT_GE(at(0, k, kX), at(0, k - 1, kX) - 1e-5);
    EXPECT_NEAR(at(0, k, kY), 0.0, 1e-4);
    EXPECT_NEAR(at(0, k, kCos), 1.0, 1e-5);
    EXPECT_GT(at(1, k, kX) - at(0, k, kX), 4.5) << "the ego's target overlaps the leader at step " << k;
    EXPECT_GT(at(0, k, kX) - at(2, k, kX), 4.5) << "the last car overlaps the ego at step " << k;
  }
  EXPECT_LT(at(0, steps - 1, kSpeed), 8.0);  // it braked, where its log keeps 12 m/s
  EXPECT_LT(at(2, steps - 1, kSpeed), at(2, h, kSpeed));
  // The followers' targets are marked as the ones that teach a reaction; the leader's is not.
  ASSERT_TRUE(b.reacting.defined());
  EXPECT_EQ(b.reacting[0][0].item<float>(), 1.0f);
  EXPECT_EQ(b.reacting[0][1].item<float>(), 0.0f);
  EXPECT_EQ(b.reacting[0][2].item<float>(), 1.0f);
  // Without the option the same draw clears the ego's targets that reach the leader instead.
  aug.brake_followers = false;
  std::mt19937_64 rng2(3);
  EXPECT_EQ(d.batch(idx, &rng2, aug).valid[0][0][steps - 1].item<float>(), 0.0f);
}

// follower_reacts_to_change, the same draw: the ego's target is its log (12 m/s) until the
// braked leader has slowed, where the IDM target brakes from the first step (a 0.6 s headway is
// shorter than IDM's 1 s); once the leader brakes it brakes too, and never into it.
TEST(ReactionTraining, ReactingFollowerKeepsItsLogUntilTheLeaderDiffers) {
  WindowDataset d({tiny_scene({{0, 0, 0, 12}, {12, 0, 0, 12}, {-14, 0, 0, 12}})}, testing::tiny_window(8, 30), 10, 10);
  AugmentConfig aug;
  aug.force_probability = 1.0, aug.force_agent_probability = 1.0, aug.force_ego_probability = 0.0;
  aug.brake_probability = 1.0, aug.brake_followers = true;
  const std::size_t idx[] = {0};
  std::mt19937_64 rng(3), rng2(3);
  const SceneTensors idm = d.batch(idx, &rng, aug);
  aug.follower_reacts_to_change = true;
  const SceneTensors b = d.batch(idx, &rng2, aug);
  const int h = 10, steps = d.config().steps();
  auto at = [&](const SceneTensors& t, int agent, int k, int field) { return t.states[0][agent][k][field].item<double>(); };
  ASSERT_EQ(b.forced[0][1].item<float>(), 1.0f);
  EXPECT_TRUE(torch::equal(b.states[0][1], idm.states[0][1]));  // the same braked leader
  EXPECT_LT(at(idm, 0, h + 1, kSpeed), 12.0 - 0.05);           // IDM: brakes at once
  EXPECT_NEAR(at(b, 0, h + 1, kSpeed), 12.0, 1e-4);            // reaction: the log
  EXPECT_NEAR(at(b, 0, h + 1, kX) - at(b, 0, h, kX), 1.2, 1e-4);
  double max_decel = 0.0;
  for (int k = h + 1; k < steps; ++k) {
    EXPECT_EQ(b.valid[0][0][k].item<float>(), 1.0f) << "step " << k;
    EXPECT_LE(at(b, 0, k, kSpeed), at(b, 0, k - 1, kSpeed) + 1e-5) << "step " << k;
    max_decel = std::max(max_decel, (at(b, 0, k - 1, kSpeed) - at(b, 0, k, kSpeed)) / 0.1);
    EXPECT_GT(at(b, 1, k, kX) - at(b, 0, k, kX), 4.5) << "the ego's target overlaps the leader at step " << k;
    EXPECT_GT(at(b, 0, k, kX) - at(b, 2, k, kX), 4.5) << "the last car overlaps the ego at step " << k;
  }
  EXPECT_LE(max_decel, aug.follower_max_decel_mps2 + 1e-3);
  EXPECT_LT(at(b, 0, steps - 1, kSpeed), 8.0);  // it braked, where its log keeps 12 m/s
  EXPECT_EQ(b.reacting[0][0].item<float>(), 1.0f);
}

// brake_speed_exponent: two leaders with a follower each, one pair at 5 m/s and one at 30 m/s.
// Drawn uniformly, each leader brakes about half the time; with weight speed^6 (30^6 : 5^6 =
// 46656 : 1) it is the fast one.
TEST(ReactionTraining, BrakeSpeedExponentFavoursTheFastLeader) {
  WindowDataset d({tiny_scene({{0, 0, 0, 5}, {12, 0, 0, 5}, {0, 20, 0, 30}, {30, 20, 0, 30}})},
                  testing::tiny_window(8, 30), 10, 10);
  const int h = 10, steps = d.config().steps();
  auto fast_braked = [&](double exponent, int draws) {
    AugmentConfig aug;
    aug.force_probability = 1.0, aug.force_agent_probability = 1.0, aug.force_ego_probability = 0.0;
    aug.brake_probability = 1.0, aug.brake_speed_exponent = exponent;
    int fast = 0, slow = 0;
    for (int seed = 0; seed < draws; ++seed) {
      std::mt19937_64 rng(seed);
      const std::size_t idx[] = {0};
      const SceneTensors b = d.batch(idx, &rng, aug);
      for (int i = 0; i < 4; ++i) {
        const double v0 = b.states[0][i][h][kSpeed].item<double>(), v1 = b.states[0][i][steps - 1][kSpeed].item<double>();
        if (v1 < v0 - 1.0) (v0 > 20.0 ? fast : slow) += 1;
      }
    }
    EXPECT_EQ(fast + slow, draws) << "one leader brakes in every draw";
    return fast;
  };
  const int uniform = fast_braked(0.0, 60);
  EXPECT_GE(uniform, 15);
  EXPECT_LE(uniform, 45);
  EXPECT_EQ(fast_braked(6.0, 60), 60);
}

// synthetic followers: a lone leader at 30 m/s, 20 m beside the parked ego (never a leader). With
// the option it gets a copy of its own motion a car length plus 0.3-1.2 s behind it, in the free
// slot, which then brakes behind it; without it, or when a real car follows, the slot stays empty.
TEST(ReactionTraining, SyntheticFollowerCopiesTheFastLeaderBehindItAndBrakes) {
  const int h = 10;
  auto draw = [&](const Scenario& sc, double probability, int seed) {
    WindowDataset d({sc}, testing::tiny_window(8, 30), 10, 10);
    AugmentConfig aug;
    aug.force_probability = 1.0, aug.force_agent_probability = 1.0, aug.force_ego_probability = 0.0;
    aug.brake_probability = 1.0, aug.brake_followers = true, aug.synthetic_follower_probability = probability;
    std::mt19937_64 rng(seed);
    const std::size_t idx[] = {0};
    return d.batch(idx, &rng, aug);
  };
  const Scenario lone = tiny_scene({{0, 20, 0, 0}, {-30, 0, 0, 30}});
  const int steps = testing::tiny_window(8, 30).steps();
  std::vector<double> headways;
  for (int seed = 0; seed < 20; ++seed) {
    const SceneTensors b = draw(lone, 1.0, seed);
    auto at = [&](int agent, int k, int field) { return b.states[0][agent][k][field].item<double>(); };
    ASSERT_EQ(b.valid[0][2].sum().item<float>(), static_cast<float>(steps)) << "seed " << seed;
    EXPECT_EQ(b.forced[0][2].item<float>(), 0.0f);  // a target
    EXPECT_EQ(b.reacting[0][2].item<float>(), 1.0f);  // a follower's
    EXPECT_TRUE(torch::equal(b.attr[0][2], b.attr[0][1]));
    ASSERT_LT(at(1, steps - 1, kSpeed), 30.0 - 2.0 * 2.9);  // the leader braked
    headways.push_back((at(1, h, kX) - at(2, h, kX) - 4.5) / 30.0);
    for (int k = 0; k <= h; ++k) {
      EXPECT_NEAR(at(2, k, kSpeed), 30.0, 1e-3);  // the leader's logged history, behind it
      EXPECT_NEAR(at(2, k, kY), at(1, k, kY), 1e-4);
      EXPECT_NEAR(at(2, k, kCos), 1.0, 1e-5);
      if (k > 0) {
        EXPECT_NEAR(at(2, k, kX) - at(2, k - 1, kX), 3.0, 1e-3);
      }
    }
    for (int k = h + 1; k < steps; ++k) {
      EXPECT_LE(at(2, k, kSpeed), at(2, k - 1, kSpeed) + 1e-5) << "step " << k;
      EXPECT_GT(at(1, k, kX) - at(2, k, kX), 4.5) << "the synthetic follower reaches the leader at step " << k;
    }
    EXPECT_LT(at(2, steps - 1, kSpeed), 30.0 - 3.0);  // it braked behind the leader
  }
  EXPECT_GE(*std::min_element(headways.begin(), headways.end()), 0.3 - 1e-3);
  EXPECT_LE(*std::max_element(headways.begin(), headways.end()), 1.2 + 1e-3);
  EXPECT_GT(*std::max_element(headways.begin(), headways.end()) - *std::min_element(headways.begin(), headways.end()), 0.3);
  // Off, the slot stays empty; a leader with a real follower (15 m behind) gets none.
  EXPECT_EQ(draw(lone, 0.0, 1).valid[0][2].sum().item<float>(), 0.0f);
  // (The real follower, unfollowed itself, may be drawn as the braking leader and get one.)
  const Scenario pair = tiny_scene({{0, 20, 0, 0}, {-30, 0, 0, 30}, {-45, 0, 0, 30}});
  int front_braked = 0;
  for (int seed = 0; seed < 20; ++seed) {
    const SceneTensors b = draw(pair, 1.0, seed);
    if (b.states[0][1][steps - 1][kSpeed].item<double>() > 30.0 - 2.0 * 2.9) continue;
    ++front_braked;
    EXPECT_EQ(b.valid[0][3].sum().item<float>(), 0.0f) << "seed " << seed;
    EXPECT_NEAR(b.states[0][2][h][kX].item<double>() - b.states[0][1][h][kX].item<double>(), -15.0, 1e-3);
  }
  EXPECT_GT(front_braked, 0);
}

// fast_window_repeats: a scene at 10 m/s and one at 25 m/s, three windows each (t0 10-12).
TEST(ReactionTraining, FastWindowsRepeatInTheEpoch) {
  WindowDataset d({tiny_scene({{0, 0, 0, 10}, {0, 20, 0, 8}}), tiny_scene({{0, 0, 0, 25}, {0, 20, 0, 0}})},
                  testing::tiny_window(8), 10, 12);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_NEAR(d.fastest_vehicle_mps(0), 10.0, 1e-9);
  EXPECT_NEAR(d.fastest_vehicle_mps(5), 25.0, 1e-9);
  TrainLoopConfig c;
  EXPECT_EQ(epoch_windows(c, d), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));  // the default: each once
  c.fast_window_repeats = 4;
  const auto list = epoch_windows(c, d);
  EXPECT_EQ(list.size(), 3u + 3u * 4u);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_EQ(std::count(list.begin(), list.end(), i), i < 3 ? 1 : 4) << "window " << i;
  c.fast_window_speed_mps = 30.0;
  EXPECT_EQ(epoch_windows(c, d).size(), 6u);
}

// Two 4.5 x 2 m vehicles heading +x: attributes [1, 2, attr] and t0 states [1, 2, 5], the
// second `ahead_m` in front of the first.
std::pair<torch::Tensor, torch::Tensor> two_cars(double ahead_m, double speed_mps = 0.0) {
  auto attr = torch::zeros({1, 2, kAgentAttrDim});
  attr.select(-1, 0).fill_(4.5), attr.select(-1, 1).fill_(2.0);
  attr.select(-1, 2 + static_cast<int>(AgentType::kVehicle)).fill_(1.0);
  auto start = torch::zeros({1, 2, kStateDim});
  start.select(-1, kCos).fill_(1.0);
  start.select(-1, kSpeed).fill_(speed_mps);
  start[0][1][kX] = ahead_m;
  return {attr, start};
}

TEST(ReactionTraining, CollisionLossPenalisesOverlapOnly) {
  auto [attr, start] = two_cars(10.0);
  auto present = torch::ones({1, 2});
  auto states = start.unsqueeze(2).repeat({1, 1, 3, 1});  // [1, 2, 3, 5]
  EXPECT_EQ(collision_loss(states, attr, present, {}, start).item<double>(), 0.0);
  states[0][1][2][kX] = 3.0;  // overlapping at the last step
  const double hit = collision_loss(states, attr, present, {}, start).item<double>();
  EXPECT_GT(hit, 0.0);
  // Pedestrians, absent agents and pairs overlapping in the log at t0 are not penalised.
  auto ped = attr.clone();
  ped[0][1].zero_(), ped[0][1][0] = 0.8, ped[0][1][1] = 0.8, ped[0][1][2 + static_cast<int>(AgentType::kPedestrian)] = 1;
  EXPECT_EQ(collision_loss(states, ped, present, {}, start).item<double>(), 0.0);
  EXPECT_EQ(collision_loss(states, attr, torch::tensor({{1.0f, 0.0f}}), {}, start).item<double>(), 0.0);
  auto overlapping_start = start.clone();
  overlapping_start[0][1][kX] = 3.0;
  EXPECT_EQ(collision_loss(states, attr, present, {}, overlapping_start).item<double>(), 0.0);
  EXPECT_EQ(collision_loss(states, attr, present, torch::ones({1, 2}), start).item<double>(), 0.0);  // both forced
  // Deeper overlap costs more, and the gradient pushes the agents apart.
  auto deeper = states.clone();
  deeper[0][1][2][kX] = 1.0;
  EXPECT_GT(collision_loss(deeper, attr, present, {}, start).item<double>(), hit);
  auto x = states.clone().requires_grad_(true);
  collision_loss(x, attr, present, {}, start).backward();
  EXPECT_LT(x.grad()[0][1][2][kX].item<double>(), 0.0);  // agent 1 (in front) moving on lowers it
  EXPECT_GT(x.grad()[0][0][2][kX].item<double>(), 0.0);  // agent 0 (behind) moving on raises it
}

// A road edge along y = -3 m pointing +x (the road on its left, y > -3), as one map segment of
// 5 points, and 2 m wide vehicles at given y: y 0 is clear of the 0.3 m margin, y -1.9 reaches
// 0.2 m into it, y -3.5 has crossed the edge (0.5 m beyond its line: 1.8 m of violation).
TEST(ReactionTraining, OffroadLossPenalisesReachingTheRoadEdge) {
  const int pp = 5, edge = 4 + kNumLightClasses + static_cast<int>(RoadType::kRoadEdge);
  auto points = torch::zeros({1, 1, pp, kMapPointDim});
  for (int k = 0; k < pp; ++k) points[0][0][k][0] = -10.0 + 10.0 * k, points[0][0][k][1] = -3.0, points[0][0][k][edge] = 1.0;
  const auto mask = torch::ones({1, 1, pp});
  auto cars = [](std::vector<double> ys) {
    const long a = static_cast<long>(ys.size());
    auto attr = torch::zeros({1, a, kAgentAttrDim});
    attr.select(-1, 0).fill_(4.5), attr.select(-1, 1).fill_(2.0);
    auto st = torch::zeros({1, a, kStateDim});
    st.select(-1, kCos).fill_(1.0);
    for (long i = 0; i < a; ++i) st[0][i][kY] = ys[i];
    return std::pair{attr, st};
  };
  const auto [attr, start] = cars({0.0, 0.0, 0.0});
  auto states = start.unsqueeze(2).clone();  // [1, 3, 1, 5]: one step
  const auto present = torch::ones({1, 3});
  EXPECT_EQ(offroad_loss(states, attr, present, {}, start, points, mask, 0.3).item<double>(), 0.0);
  states[0][1][0][kY] = -1.9, states[0][2][0][kY] = -3.5;
  const double expected = (0.5 * 0.2 * 0.2 + (1.8 - 0.5)) / 3.0;  // Huber of 1 m; mean over 3 agent-steps
  EXPECT_NEAR(offroad_loss(states, attr, present, {}, start, points, mask, 0.3).item<double>(), expected, 1e-5);
  // The gradient moves the cars back onto the road (+y), not along it.
  auto x = states.clone().requires_grad_(true);
  offroad_loss(x, attr, present, {}, start, points, mask, 0.3).backward();
  EXPECT_LT(x.grad()[0][1][0][kY].item<double>(), 0.0);
  EXPECT_LT(x.grad()[0][2][0][kY].item<double>(), 0.0);
  EXPECT_NEAR(x.grad()[0][1][0][kX].item<double>(), 0.0, 1e-9);
  // Left out: forced agents, pedestrians, absent agents, cars already at the edge at t0, and
  // everything without a road edge in the map.
  auto forced = torch::tensor({{0.0f, 1.0f, 1.0f}});
  EXPECT_EQ(offroad_loss(states, attr, present, forced, start, points, mask, 0.3).item<double>(), 0.0);
  auto ped = attr.clone();
  ped[0][1].zero_(), ped[0][1][0] = 0.8, ped[0][1][1] = 0.8, ped[0][1][2 + static_cast<int>(AgentType::kPedestrian)] = 1;
  ped[0][2] = ped[0][1];
  EXPECT_EQ(offroad_loss(states, ped, present, {}, start, points, mask, 0.3).item<double>(), 0.0);
  auto at_kerb = start.clone();
  at_kerb[0][1][kY] = -2.0, at_kerb[0][2][kY] = -3.2;
  EXPECT_EQ(offroad_loss(states, attr, present, {}, at_kerb, points, mask, 0.3).item<double>(), 0.0);
  auto lane = points.clone();
  lane.select(-1, edge).zero_();
  EXPECT_EQ(offroad_loss(states, attr, present, {}, start, lane, mask, 0.3).item<double>(), 0.0);
}

TEST(ReactionTraining, HeadwayLossAsksTheFollowerToKeepItsDistance) {
  // Agent 0 follows agent 1 in its lane, 4.5 m cars: 20 m apart at t0 (gap 15.5 m), 10 m/s.
  auto [attr, start] = two_cars(20.0, 10.0);
  auto present = torch::ones({1, 2});
  auto states = start.unsqueeze(2).repeat({1, 1, 3, 1});  // [1, 2, 3, 5]
  const double time_s = 1.0, gap_m = 2.0;                  // desired gap 12 m at 10 m/s
  EXPECT_EQ(headway_loss(states, attr, present, {}, start, time_s, gap_m).item<double>(), 0.0);
  states[0][0][2][kX] = 10.0;  // the follower closes to a 5.5 m gap at the last step
  const double close = headway_loss(states, attr, present, {}, start, time_s, gap_m).item<double>();
  EXPECT_NEAR(close, (12.0 - 5.5 - 0.5) / 6.0, 1e-4);  // one violating pair-step (Huber, linear part) / 6 agent-steps
  // A car in the next lane (3.7 m to the left) or behind is not a leader.
  auto beside = states.clone();
  beside[0][1].select(-1, kY).fill_(3.7);
  EXPECT_EQ(headway_loss(beside, attr, present, {}, start, time_s, gap_m).item<double>(), 0.0);
  auto behind = states.clone();
  behind[0][1].select(-1, kX).fill_(-20.0);
  auto behind_start = start.clone();
  behind_start[0][1][kX] = -20.0;
  EXPECT_EQ(headway_loss(behind, attr, present, {}, behind_start, time_s, gap_m).item<double>(), 0.0);
  // Pairs already too close at t0, pedestrians and absent agents are left out.
  auto close_start = start.clone();
  close_start[0][1][kX] = 10.0;
  EXPECT_EQ(headway_loss(states, attr, present, {}, close_start, time_s, gap_m).item<double>(), 0.0);
  EXPECT_EQ(headway_loss(states, attr, torch::tensor({{1.0f, 0.0f}}), {}, start, time_s, gap_m).item<double>(), 0.0);
  // The gradient asks the follower to drop back and slow down; the leader gets none.
  auto x = states.clone().requires_grad_(true);
  headway_loss(x, attr, present, {}, start, time_s, gap_m).backward();
  EXPECT_GT(x.grad()[0][0][2][kX].item<double>(), 0.0);
  EXPECT_GT(x.grad()[0][0][2][kSpeed].item<double>(), 0.0);
  EXPECT_EQ(x.grad()[0][1][2][kX].item<double>(), 0.0);
  EXPECT_EQ(x.grad()[0][0][2][kY].item<double>(), 0.0);  // no swerving: the lateral gate is a constant
}

TEST(ReactionTraining, WeightedImitationLossWeighsAgents) {
  auto target = torch::zeros({1, 2, 3, kStateDim});
  target.select(-1, kCos).fill_(1.0);
  auto pred = target.clone();
  pred[0][0].select(-1, kX).fill_(0.5);  // only agent 0 is off
  auto valid = torch::ones({1, 2, 3});
  const double equal = weighted_imitation_loss(pred, target, valid, torch::ones({1, 2}), 1.0, 1.0).item<double>();
  EXPECT_NEAR(equal, imitation_loss(pred, target, valid, 1.0, 1.0).item<double>(), 1e-7);
  const double heavy0 =
      weighted_imitation_loss(pred, target, valid, torch::tensor({{3.0f, 1.0f}}), 1.0, 1.0).item<double>();
  EXPECT_NEAR(heavy0, 0.125 * 3 / 4.0, 1e-6);  // Huber(0.5) = 0.125 on agent 0, weight 3 of 4
  EXPECT_GT(heavy0, equal);
}

TEST(ReactionTraining, MapSegmentsNearEveryAgent) {
  // A long lane along y = 0 for the ego, and a far agent at x = 200 on its own lane y = 50.
  Scenario sc = tiny_scene({{0, 0, 0, 5}, {200, 50, 0, 5}});
  Polyline near, far;
  near.type = far.type = RoadType::kLane;
  for (int k = 0; k <= 200; ++k) near.points_m.push_back({k * 0.5 - 50.0, 0.0});
  for (int k = 0; k <= 40; ++k) far.points_m.push_back({180.0 + k * 0.5, 50.0});
  sc.road_graph = RoadGraph({near, far});
  const auto segments = split_map(sc.road_graph, 5);
  const std::vector<std::vector<Vec2>> anchors = {path_anchors({0, 0}, 0.0, 5.0), path_anchors({200, 50}, 0.0, 5.0)};
  const auto centre = select_segments(MapSelection::kCentre, segments, anchors, 1000.0, 4);
  const auto agents = select_segments(MapSelection::kAgents, segments, anchors, 1000.0, 4);
  auto on_far = [&](const std::vector<int>& chosen) {
    int n = 0;
    for (int si : chosen) n += segments[si].polyline == 1;
    return n;
  };
  EXPECT_EQ(on_far(centre), 0);
  EXPECT_EQ(on_far(agents), 2);  // round robin: two each
  EXPECT_EQ(agents.size(), 4u);
  EXPECT_EQ(agents[0], centre[0]);  // the centre agent's nearest comes first
}

}  // namespace
}  // namespace imapsim::learning
