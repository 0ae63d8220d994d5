#include <gtest/gtest.h>

#include "env/core/error.h"
#include "learning/baseline_predictors.h"
#include "planners/ego_rollout.h"
#include "planners/ibr_mpc.h"
#include "planners/ilf_mpc.h"
#include "agents/imap/imap_predictor.h"
#include "planners/reference_guess.h"
#include "learning/segment_distances.h"
#include "planners/tensor_geometry.h"
#include "planners/road_tensors.h"
#include "tests/planners/planning_fixture.h"

namespace imapsim::planners {
namespace {

using testing::lane_change_scene;
using testing::planning_scene;
using testing::random_net;

// Lane change into the left lane (y = 3.7 m) behind the slow car ahead: the paper's reward
// terms (section 5.2) with the reference lane and a terminal heading along the road.
PlanningProblem lane_change_problem() {
  const auto s = lane_change_scene();
  PlanningProblem p;
  p.scene = planning_scene(s);
  p.reward.reference = nearest_lane_tensor(s.road_graph, {0.0, 3.7}, Se2{});
  p.reward.target_heading_rad = 0.0;
  return p;
}

MpcConfig small_mpc(int horizon) {
  MpcConfig c;
  c.horizon = horizon;
  c.cem.samples = 64;
  c.cem.elites = 8;
  c.weights.proximity = 1.0;
  c.weights.heading = 2.0;
  c.weights.accel = 0.01;
  c.weights.yaw_rate = 0.1;
  c.weights.lane = 1.0;
  c.weights.collision = 100.0;
  c.seed = 7;
  return c;
}

double reward_of(const MpcConfig& c, const PlanningProblem& p, learning::Predictor& pred, const torch::Tensor& actions) {
  pred.prepare(p.scene, c.horizon);
  const auto states = rollout_ego(p.scene.ego_state0(), actions.unsqueeze(0), c.cem.dynamics);
  return detail::score(c, p, states, actions.unsqueeze(0), pred.predict(states)).total.item<double>();
}

void expect_inside_bounds(const torch::Tensor& actions, const DynamicsConfig& d) {
  EXPECT_LE(actions.select(-1, 0).abs().max().item<double>(), d.max_accel_mps2);
  EXPECT_LE(actions.select(-1, 1).abs().max().item<double>(), d.max_yaw_rate_radps);
}

TEST(IlfMpc, ChangesLaneWithConstantVelocityPredictions) {
  torch::set_num_threads(1);
  const auto problem = lane_change_problem();
  IlfConfig c;
  c.mpc = small_mpc(30);
  c.iterations = 20;
  auto cv = std::make_shared<learning::ConstantVelocityPredictor>();
  IlfMpc planner(c, cv);
  EXPECT_EQ(planner.name(), "mpc");  // non-reactive: the baseline
  const auto r = planner.plan(problem);
  ASSERT_EQ(r.actions.sizes(), (std::vector<long>{30, 2}));
  ASSERT_EQ(r.ego_states.sizes(), (std::vector<long>{30, 5}));
  expect_inside_bounds(r.actions, c.mpc.cem.dynamics);
  expect_inside_bounds(r.best_sample, c.mpc.cem.dynamics);
  const double zero = reward_of(c.mpc, problem, *cv, torch::zeros({30, 2}));
  EXPECT_GT(r.total_reward(), zero + 10.0);
  // Ends in the left lane, roughly along it.
  EXPECT_NEAR(r.ego_states[29][1].item<float>(), 3.7, 0.7) << r.ego_states;
  EXPECT_LT(r.reward.heading.abs().item<float>(), 2.0 * 0.3);
  EXPECT_EQ(r.reward.collision.item<float>(), 0.0f);
  // The reward of the returned plan is the one the diagnostics report; the record has one
  // entry per iteration; a non-reactive prediction is computed once (+ once for the start, the
  // warm start against the reference guess, and once for the result).
  EXPECT_NEAR(r.total_reward(), reward_of(c.mpc, problem, *cv, r.actions), 1e-3);
  EXPECT_EQ(r.record.iterations.size(), 20u);
  EXPECT_EQ(r.predictor_calls, 3);
  EXPECT_GT(r.record.iterations.back().elite_mean_reward, r.record.iterations.front().elite_mean_reward);
  const int n = iterations_to_within(r.record.elite_mean_rewards(), 0.01);
  EXPECT_GE(n, 1);
  EXPECT_LE(n, 20);
  EXPECT_GT(r.wall_s, 0.0);
}

// A bend like scenarios/planning/08's: the reference turns left by 0.6 rad from 2 m ahead, with
// road edges 3 m either side, so that driving on straight leaves the road within 12 m. The
// search starts from the reference guess, which scores higher than going straight, and the plan
// is never worse than the best sample.
TEST(IlfMpc, FollowsABendingReferenceFromAStraightStart) {
  torch::set_num_threads(1);
  std::vector<Vec2> line, left, right;
  auto add = [&](Vec2 p, double heading) {
    const Vec2 normal{-std::sin(heading), std::cos(heading)};
    line.push_back(p), left.push_back(p + 3.0 * normal), right.push_back(p - 3.0 * normal);
  };
  for (double x = -5.0; x < 2.0; x += 1.0) add({x, 0.0}, 0.0);
  for (double a = 0.0; a < 0.6; a += 0.03) add({2.0 + 20.0 * std::sin(a), 20.0 * (1.0 - std::cos(a))}, a);
  const Vec2 end{2.0 + 20.0 * std::sin(0.6), 20.0 * (1.0 - std::cos(0.6))};
  for (double d = 0.0; d <= 50.0; d += 1.0) add(end + d * Vec2{std::cos(0.6), std::sin(0.6)}, 0.6);
  std::vector<double> edges;
  for (const auto* side : {&left, &right})
    for (std::size_t k = 0; k + 1 < side->size(); ++k)
      edges.insert(edges.end(), {(*side)[k].x, (*side)[k].y, (*side)[k + 1].x, (*side)[k + 1].y});
  PlanningProblem problem;
  problem.scene = planning_scene(imapsim::testing::scenario_with({imapsim::testing::straight_track(1, 0, 0, 6.0)}));
  problem.reward.reference = polyline_tensor(line, Se2{});
  problem.reward.road_edges = torch::tensor(edges, torch::kFloat64).reshape({-1, 4}).to(torch::kFloat32);
  problem.reward.target_heading_rad = 0.6;
  IlfConfig c;
  c.mpc = small_mpc(30);
  c.mpc.weights = RewardWeights{};
  c.mpc.weights.accel = 0.05, c.mpc.weights.yaw_rate = 0.5, c.mpc.weights.lane = 0.5;
  c.mpc.weights.speed = 0.02, c.mpc.weights.target_speed_mps = 8.7;
  c.mpc.cem.include_mean = true;
  c.iterations = 10;
  auto cv = std::make_shared<learning::ConstantVelocityPredictor>();
  const auto plan = [&](bool guess, bool keep_best) {
    IlfConfig k = c;
    k.mpc.reference_guess = guess, k.mpc.keep_best_sample = keep_best;
    return IlfMpc(k, cv).plan(problem);
  };
  const auto r = plan(true, true);
  const auto guess = reference_guess(problem.scene.ego_state0(), problem.reward.reference, 30, 8.7, c.mpc.cem.dynamics);
  EXPECT_GE(r.total_reward(), reward_of(c.mpc, problem, *cv, guess) - 1e-3);
  EXPECT_EQ(r.reward.offroad.item<float>(), 0.0f);
  const auto off = learning::point_polyline_distance(r.ego_states.narrow(1, 0, 2).unsqueeze(0), problem.reward.reference)[0];
  EXPECT_LT(off.max().item<float>(), 1.0f) << r.ego_states;
  EXPECT_GE(r.total_reward(), plan(false, false).total_reward());
  // keep_best_sample alone: the plan is never worse than the best candidate scored.
  const auto kept = plan(false, true);
  EXPECT_GE(kept.total_reward(), kept.best_sample_reward - 1e-3);
}

TEST(IlfMpc, DeterministicForASeed) {
  torch::set_num_threads(1);
  const auto problem = lane_change_problem();
  IlfConfig c;
  c.mpc = small_mpc(20);
  c.iterations = 3;
  auto cv = std::make_shared<learning::ConstantVelocityPredictor>();
  const auto a = IlfMpc(c, cv).plan(problem).actions;
  const auto b = IlfMpc(c, cv).plan(problem).actions;
  c.mpc.seed = 8;
  const auto d = IlfMpc(c, cv).plan(problem).actions;
  EXPECT_TRUE(torch::equal(a, b));
  EXPECT_FALSE(torch::equal(a, d));
  // Consecutive plans of one planner draw fresh samples (receding horizon), reproducibly.
  c.mpc.seed = 7;
  IlfMpc p1(c, cv), p2(c, cv);
  p1.plan(problem);
  p2.plan(problem);
  EXPECT_TRUE(torch::equal(p1.plan(problem).actions, p2.plan(problem).actions));
}

TEST(IlfMpc, BrakesOrSwervesForASlowCarAhead) {
  torch::set_num_threads(1);
  const auto s = lane_change_scene();
  PlanningProblem p;
  p.scene = planning_scene(s);
  // No reference lane: only the collision, effort and heading terms, a target speed and the
  // road edges. Keeping 10 m/s in lane hits agent 2 (constant velocity 3 m/s, 25 m ahead).
  p.reward.target_heading_rad = 0.0;
  p.reward.road_edges = road_edge_segments(s.road_graph, {0, 0}, 50.0, Se2{});
  IlfConfig c;
  c.mpc = small_mpc(35);
  c.mpc.weights.lane = 0.0;
  c.mpc.weights.proximity = 0.0;
  c.mpc.weights.speed = 0.05, c.mpc.weights.target_speed_mps = 10.0;
  c.iterations = 12;
  auto cv = std::make_shared<learning::ConstantVelocityPredictor>();
  const auto r = IlfMpc(c, cv).plan(p);
  // Keeping the speed (zero actions) collides; the plan does not.
  cv->prepare(p.scene, 35);
  const auto keep = rollout_ego(p.scene.ego_state0(), torch::zeros({1, 35, 2}), c.mpc.cem.dynamics);
  const auto keep_terms = detail::score(c.mpc, p, keep, torch::zeros({1, 35, 2}), cv->predict(keep));
  EXPECT_LT(keep_terms.collision.item<float>(), -1.0f);
  EXPECT_EQ(r.reward.collision.item<float>(), 0.0f) << r.ego_states;
  EXPECT_GT(r.total_reward(), keep_terms.total.item<double>());
}

TEST(IbrMpc, EqualsIlfWithANonReactivePredictor) {
  // With predictions that ignore the ego, Algorithm 2 with one CEM iteration per outer
  // iteration is Algorithm 1: same samples, same objective, same plan.
  torch::set_num_threads(1);
  const auto problem = lane_change_problem();
  auto log = std::make_shared<learning::LogReplayPredictor>();
  IlfConfig ilf;
  ilf.mpc = small_mpc(25);
  ilf.iterations = 6;
  IbrConfig ibr;
  ibr.mpc = ilf.mpc;
  ibr.outer_iterations = 6;
  ibr.cem_iterations = 1;
  const auto a = IlfMpc(ilf, log).plan(problem);
  const auto b = IbrMpc(ibr, log).plan(problem);
  EXPECT_TRUE(torch::equal(a.actions, b.actions));
  EXPECT_EQ(b.predictor_calls, 3);
  EXPECT_EQ(b.record.iterations.size(), 6u);
}

TEST(IbrMpc, ChangesLaneWithConstantVelocityPredictions) {
  torch::set_num_threads(1);
  const auto problem = lane_change_problem();
  IbrConfig c;
  c.mpc = small_mpc(30);
  c.outer_iterations = 10;
  c.cem_iterations = 2;
  auto cv = std::make_shared<learning::ConstantVelocityPredictor>();
  const auto r = IbrMpc(c, cv).plan(problem);
  expect_inside_bounds(r.actions, c.mpc.cem.dynamics);
  EXPECT_EQ(r.record.iterations.size(), 20u);
  EXPECT_NEAR(r.ego_states[29][1].item<float>(), 3.7, 0.7) << r.ego_states;
  EXPECT_GT(r.total_reward(), reward_of(c.mpc, problem, *cv, torch::zeros({30, 2})) + 10.0);
}

TEST(IlfMpc, RollsTheImapPolicyOutForEveryCandidate) {
  torch::set_num_threads(1);
  auto net = random_net();
  auto problem = lane_change_problem();
  IlfConfig c;
  c.mpc = small_mpc(15);
  c.mpc.cem.samples = 16, c.mpc.cem.elites = 4;
  c.iterations = 4;
  auto imap_pred = std::make_shared<imap::ImapPredictor>(net);
  IlfMpc planner(c, imap_pred);
  EXPECT_EQ(planner.name(), "ilf_mpc");
  const auto r = planner.plan(problem);
  expect_inside_bounds(r.actions, c.mpc.cem.dynamics);
  // One batched rollout of M candidates per iteration, plus two of 2 rows: the start (warm
  // start and reference guess) and the returned plan (the final mean and the best sample).
  EXPECT_EQ(r.predictor_calls, 6);
  EXPECT_EQ(r.predictor_rows, 2 + 4 * 16 + 2);
  // The returned prediction is the policy's reaction to the returned plan.
  torch::NoGradGuard g;
  const auto enc = imap::encode_history(net, problem.scene.scene, 10, 10);
  imap::RolloutOptions o;
  o.horizon = 15;
  o.forced_mask = torch::tensor({{1.0f, 0.0f, 0.0f, 0.0f}});
  o.forced_states = torch::zeros({1, 4, 15, 5});
  o.forced_states[0][0] = rollout_ego(problem.scene.ego_state0(), r.actions.unsqueeze(0), c.mpc.cem.dynamics)[0];
  EXPECT_TRUE(torch::allclose(r.prediction.states, imap::rollout(net, enc, o).states, 1e-5, 1e-5));
  // Deterministic for a seed with the policy in the loop, too.
  EXPECT_TRUE(torch::equal(IlfMpc(c, std::make_shared<imap::ImapPredictor>(net)).plan(problem).actions, r.actions));
}

TEST(IbrMpc, OneSingleRowRolloutPerOuterIteration) {
  torch::set_num_threads(1);
  auto net = random_net();
  const auto problem = lane_change_problem();
  IbrConfig c;
  c.mpc = small_mpc(15);
  c.mpc.cem.samples = 16, c.mpc.cem.elites = 4;
  c.outer_iterations = 4;
  c.cem_iterations = 2;
  const auto r = IbrMpc(c, std::make_shared<imap::ImapPredictor>(net)).plan(problem);
  expect_inside_bounds(r.actions, c.mpc.cem.dynamics);
  // One row per outer iteration after the first, plus the start's and the result's two rows: the
  // first best response is to the start's row of the start's call.
  EXPECT_EQ(r.predictor_calls, 5);
  EXPECT_EQ(r.predictor_rows, 2 + 3 + 2);
  EXPECT_EQ(r.record.iterations.size(), 8u);
}

TEST(Planner, WarmStartAndShift) {
  const auto plan = torch::tensor({{1.0, 0.1}, {2.0, 0.2}, {3.0, 0.3}});
  EXPECT_TRUE(torch::equal(shift_plan(plan), torch::tensor({{2.0, 0.2}, {3.0, 0.3}, {3.0, 0.3}})));
  EXPECT_TRUE(torch::equal(shift_plan(plan, 5), torch::tensor({{3.0, 0.3}, {3.0, 0.3}, {3.0, 0.3}})));
  EXPECT_TRUE(torch::equal(shift_plan(plan, 0), plan));

  torch::set_num_threads(1);
  const auto problem = lane_change_problem();
  IlfConfig c;
  c.mpc = small_mpc(20);
  c.iterations = 2;
  c.mpc.cem.include_mean = true;  // the warm start is scored
  auto cv = std::make_shared<learning::ConstantVelocityPredictor>();
  IlfMpc planner(c, cv);
  const auto first = planner.plan(problem);
  const auto second = planner.plan(problem, first.actions);
  EXPECT_GE(second.best_sample_reward, reward_of(c.mpc, problem, *cv, first.actions) - 1e-3);
  EXPECT_THROW(planner.plan(problem, torch::zeros({19, 2})), ContractError);
  auto bad = problem;
  bad.scene.ego_index = 4;
  EXPECT_THROW(planner.plan(bad), ContractError);
}

}  // namespace
}  // namespace imapsim::planners
