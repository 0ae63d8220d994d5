#include "planners/reward.h"

#include <gtest/gtest.h>

#include <cmath>

#include "env/core/error.h"
#include "planners/tensor_geometry.h"

namespace imapsim::planners {
namespace {

using torch::indexing::Slice;

// A state [5] at (x, y) with heading h and speed v.
torch::Tensor st(double x, double y, double h = 0.0, double v = 0.0) {
  return torch::tensor({x, y, std::cos(h), std::sin(h), v}, torch::kFloat64);
}

// M = 2 candidates, H = 2 steps, A = 3 agents (row 0 is the ego's own row, masked).
struct Case {
  JointTrajectories j;
  Case() {
    j.ego_states = torch::stack({torch::stack({st(0, 0), st(1, 0)}), torch::stack({st(0, 0), st(0, 0)})});
    j.ego_actions = torch::zeros({2, 2, 2}, torch::kFloat64);
    j.ego_size = torch::tensor({4.0, 2.0}, torch::kFloat64);
    auto others = torch::stack({torch::stack({st(0, 0), st(0, 0)}),           // ego row (ignored)
                                torch::stack({st(3, 4), st(3, 4)}),
                                torch::stack({st(0, 0.5), st(10, 0)})});
    j.agent_states = others.unsqueeze(0).repeat({2, 1, 1, 1});
    j.agent_mask = torch::tensor({{0.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}}, torch::kFloat64).unsqueeze(0).repeat({2, 1, 1});
    j.agent_sizes = torch::tensor({{4.0, 2.0}, {4.0, 2.0}, {4.0, 2.0}}, torch::kFloat64);
  }
};

RewardWeights only(double RewardWeights::*field, double value) {
  RewardWeights w;
  w.proximity = w.heading = w.accel = w.yaw_rate = w.lane = w.collision = w.offroad = w.speed = 0.0;
  w.adversarial_speed = 0.0;
  w.*field = value;
  return w;
}

void expect_only(const RewardTerms& r, const torch::Tensor& term) {
  EXPECT_TRUE(torch::allclose(r.total, term)) << r.total << term;
}

TEST(Reward, ProximityIsInverseDistanceToPresentOthers) {
  Case c;
  auto w = only(&RewardWeights::proximity, 2.0);
  const auto r = evaluate_reward(w, {}, c.j);
  // Candidate 0: 1/5 + 1/|(1,0)-(3,4)| + 1/9 (agent 2 is masked at step 0).
  EXPECT_NEAR(r.proximity[0].item<double>(), -2.0 * (0.2 + 1.0 / std::sqrt(20.0) + 1.0 / 9.0), 1e-12);
  EXPECT_NEAR(r.proximity[1].item<double>(), -2.0 * (0.2 + 0.2 + 0.1), 1e-12);
  expect_only(r, r.proximity);
  // Unmasked, agent 2 at 0.5 m counts as min_distance (1 m): 1/1.
  c.j.agent_mask[1][2][0] = 1.0;
  const auto r2 = evaluate_reward(w, {}, c.j);
  EXPECT_NEAR(r2.proximity[1].item<double>(), -2.0 * (0.2 + 0.2 + 0.1 + 1.0), 1e-12);
}

TEST(Reward, TerminalHeadingErrorIsWrapped) {
  Case c;
  c.j.ego_states[0][1] = st(1, 0, M_PI - 0.1);
  c.j.ego_states[1][1] = st(0, 0, 0.0);
  RewardContext ctx;
  auto w = only(&RewardWeights::heading, 3.0);
  EXPECT_EQ(evaluate_reward(w, ctx, c.j).heading.abs().sum().item<double>(), 0.0);  // no target: no term
  ctx.target_heading_rad = -M_PI + 0.1;
  const auto r = evaluate_reward(w, ctx, c.j);
  EXPECT_NEAR(r.heading[0].item<double>(), -3.0 * 0.2, 1e-9);  // across the +-pi cut: 0.2 rad, not 2pi - 0.2
  EXPECT_NEAR(r.heading[1].item<double>(), -3.0 * (M_PI - 0.1), 1e-9);
  expect_only(r, r.heading);
}

TEST(Reward, ActionEffort) {
  Case c;
  c.j.ego_actions[0] = torch::tensor({{1.0, 0.5}, {-2.0, 0.0}}, torch::kFloat64);
  RewardWeights w = only(&RewardWeights::accel, 1.0);
  w.yaw_rate = 1.0;
  auto r = evaluate_reward(w, {}, c.j);
  EXPECT_NEAR(r.action[0].item<double>(), -(1.0 + 0.25 + 4.0), 1e-12);  // paper: -||a||^2
  EXPECT_EQ(r.action[1].item<double>(), 0.0);
  w.accel = 0.1, w.yaw_rate = 2.0;
  r = evaluate_reward(w, {}, c.j);
  EXPECT_NEAR(r.action[0].item<double>(), -(0.1 * 5.0 + 2.0 * 0.25), 1e-12);
  expect_only(r, r.action);
}

TEST(Reward, OrthogonalDistanceToTheReferencePolyline) {
  Case c;
  c.j.ego_states[0][0] = st(5, 0), c.j.ego_states[0][1] = st(12, 5);
  c.j.ego_states[1][0] = st(11, 1), c.j.ego_states[1][1] = st(10, 7);
  RewardContext ctx;
  ctx.reference = torch::tensor({{0.0, 2.0}, {10.0, 2.0}, {10.0, 12.0}}, torch::kFloat32);  // any dtype
  const auto r = evaluate_reward(only(&RewardWeights::lane, 0.5), ctx, c.j);
  EXPECT_NEAR(r.lane[0].item<double>(), -0.5 * (2.0 + 2.0), 1e-6);
  EXPECT_NEAR(r.lane[1].item<double>(), -0.5 * (std::sqrt(2.0) + 0.0), 1e-6);
  expect_only(r, r.lane);
}

TEST(Reward, CollisionIsTheCoverPenetration) {
  Case c;
  // Candidate 0 overlaps agent 1 side by side at step 0 (1.5 m apart) and agent 2 crossing
  // 3 m ahead at step 1; candidate 1 is far from both.
  c.j.agent_states[0][1][0] = st(0, 1.5);
  c.j.agent_states[0][2][1] = st(4, 0, M_PI / 2);
  c.j.ego_states[0][1] = st(1, 0);
  c.j.ego_states[1] = torch::stack({st(50, 50), st(50, 50)});
  const double r4x2 = std::sqrt(std::pow(4.0 / 6.0, 2) + 1.0);
  const auto r = evaluate_reward(only(&RewardWeights::collision, 10.0), {}, c.j);
  const double d1 = 2 * r4x2 - 1.5, d2 = 2 * r4x2 - (4.0 - (1.0 + 4.0 / 3.0));
  EXPECT_NEAR(r.collision[0].item<double>(), -10.0 * (d1 + d2), 1e-9);
  EXPECT_EQ(r.collision[1].item<double>(), 0.0);
  expect_only(r, r.collision);
  // A masked agent never collides (agent 2 at step 0 sits on the ego).
  c.j.agent_states[1][2][0] = st(50, 50);
  EXPECT_EQ(evaluate_reward(only(&RewardWeights::collision, 10.0), {}, c.j).collision[1].item<double>(), 0.0);
}

TEST(Reward, OffroadIsCoverDepthAcrossRoadEdges) {
  Case c;
  c.j.ego_states[0][0] = st(0, 0.5), c.j.ego_states[0][1] = st(0, 0.0);
  c.j.ego_states[1][0] = st(0, -5.0), c.j.ego_states[1][1] = st(0, 2.0);  // straddling the edge
  RewardContext ctx;
  ctx.road_edges = torch::tensor({{-10.0, 1.5, 10.0, 1.5}}, torch::kFloat64);
  const double r4x2 = std::sqrt(std::pow(4.0 / 6.0, 2) + 1.0);
  const auto r = evaluate_reward(only(&RewardWeights::offroad, 4.0), ctx, c.j);
  EXPECT_NEAR(r.offroad[0].item<double>(), -4.0 * (r4x2 - 1.0), 1e-9);  // cover overhang of a touching box
  EXPECT_NEAR(r.offroad[1].item<double>(), -4.0 * (r4x2 - 0.5), 1e-9);
  // Edges are boundaries with no inside (as in env/collision): a cover wholly beyond one is not
  // penalised; a plan pays for the steps where it crosses.
  c.j.ego_states[1][1] = st(0, 3.0);
  EXPECT_EQ(evaluate_reward(only(&RewardWeights::offroad, 4.0), ctx, c.j).offroad[1].item<double>(), 0.0);
  expect_only(r, r.offroad);
  ctx.road_edges = torch::zeros({0, 4}, torch::kFloat64);
  EXPECT_EQ(evaluate_reward(only(&RewardWeights::offroad, 4.0), ctx, c.j).total.abs().sum().item<double>(), 0.0);
}

TEST(Reward, SpeedTracking) {
  Case c;
  c.j.ego_states[0][0] = st(0, 0, 0, 2.0), c.j.ego_states[0][1] = st(0, 0, 0, 4.0);
  auto w = only(&RewardWeights::speed, 0.5);
  w.target_speed_mps = 3.0;
  const auto r = evaluate_reward(w, {}, c.j);
  EXPECT_NEAR(r.speed[0].item<double>(), -0.5 * 2.0, 1e-12);
  EXPECT_NEAR(r.speed[1].item<double>(), -0.5 * 18.0, 1e-12);
}

TEST(Reward, AdversarialSpeedOfTheTarget) {
  Case c;
  c.j.agent_states[0][1][0][4] = 3.0, c.j.agent_states[0][1][1][4] = 5.0;
  c.j.agent_states[1][1][0][4] = 1.0, c.j.agent_states[1][1][1][4] = 0.0;
  RewardContext ctx;
  ctx.adversarial_target = 1;
  auto w = only(&RewardWeights::adversarial_speed, 2.0);
  auto r = evaluate_reward(w, ctx, c.j);
  EXPECT_NEAR(r.adversarial[0].item<double>(), -2.0 * 8.0, 1e-12);
  EXPECT_NEAR(r.adversarial[1].item<double>(), -2.0 * 1.0, 1e-12);
  expect_only(r, r.adversarial);
  ctx.adversarial_target = 2;  // agent 2 is masked at step 0
  c.j.agent_states[0][2][0][4] = 7.0, c.j.agent_states[0][2][1][4] = 2.0;
  EXPECT_NEAR(evaluate_reward(w, ctx, c.j).adversarial[0].item<double>(), -2.0 * 2.0, 1e-12);
  ctx.adversarial_target = 3;
  EXPECT_THROW(evaluate_reward(w, ctx, c.j), ContractError);
}

TEST(Reward, SharedPredictionBroadcastsOverCandidates) {
  Case c;
  RewardWeights w;  // every term on
  w.speed = 0.3, w.target_speed_mps = 1.0, w.adversarial_speed = 0.5;
  RewardContext ctx;
  ctx.reference = torch::tensor({{0.0, 1.0}, {5.0, 1.0}}, torch::kFloat64);
  ctx.target_heading_rad = 0.3;
  ctx.adversarial_target = 1;
  ctx.road_edges = torch::tensor({{-10.0, 1.5, 10.0, 1.5}}, torch::kFloat64);
  c.j.ego_actions = torch::rand({2, 2, 2}, torch::kFloat64);
  const auto full = evaluate_reward(w, ctx, c.j);
  auto shared = c.j;
  shared.agent_states = c.j.agent_states.narrow(0, 0, 1);
  shared.agent_mask = c.j.agent_mask.narrow(0, 0, 1);
  const auto r = evaluate_reward(w, ctx, shared);
  EXPECT_TRUE(torch::allclose(r.total, full.total));
  EXPECT_TRUE(torch::allclose(full.total, full.proximity + full.heading + full.action + full.lane +
                                              full.collision + full.offroad + full.speed + full.adversarial));
  EXPECT_EQ(r.total.sizes(), (std::vector<long>{2}));
}

TEST(Reward, RejectsMismatchedShapes) {
  Case c;
  auto bad = c.j;
  bad.agent_mask = c.j.agent_mask.narrow(2, 0, 1);
  EXPECT_THROW(evaluate_reward({}, {}, bad), ContractError);
  bad = c.j;
  bad.ego_actions = torch::zeros({2, 3, 2}, torch::kFloat64);
  EXPECT_THROW(evaluate_reward({}, {}, bad), ContractError);
}

}  // namespace
}  // namespace imapsim::planners
