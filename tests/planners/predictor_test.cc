#include <gtest/gtest.h>

#include "learning/torch_unicycle.h"
#include "env/core/error.h"
#include "learning/baseline_predictors.h"
#include "planners/ego_rollout.h"
#include "agents/imap/imap_predictor.h"
#include "tests/planners/planning_fixture.h"

namespace imapsim::planners {
namespace {

using testing::lane_change_scene;
using testing::planning_scene;
using testing::random_net;

// Ego candidates [M, H, 5]: constant accelerations and yaw rates from the scene's ego state.
torch::Tensor ego_candidates(const learning::PredictionScene& ps, const std::vector<std::pair<double, double>>& actions, int h) {
  std::vector<torch::Tensor> rows;
  for (auto [a, r] : actions) rows.push_back(torch::tensor({a, r}, torch::kFloat32).expand({h, 2}));
  return rollout_ego(ps.ego_state0(), torch::stack(rows), DynamicsConfig{});
}

TEST(EgoRollout, MatchesTheEngineUnicycle) {
  const auto s0 = torch::tensor({1.0, -2.0, std::cos(0.3), std::sin(0.3), 4.0}, torch::kFloat64);
  const auto actions = torch::tensor({{{2.0, 0.5}, {-5.0, -1.0}, {-5.0, 0.2}, {1.0, 0.0}}}, torch::kFloat64);
  const auto states = rollout_ego(s0, actions, DynamicsConfig{});
  ASSERT_EQ(states.sizes(), (std::vector<long>{1, 4, 5}));
  AgentState s{1.0, -2.0, std::cos(0.3), std::sin(0.3), 4.0};
  for (int k = 0; k < 4; ++k) {
    s = step_unicycle(s, {actions[0][k][0].item<double>(), actions[0][k][1].item<double>()}, DynamicsConfig{});
    const auto got = learning::to_states(states[0].narrow(0, k, 1))[0];
    EXPECT_NEAR(got.x_m, s.x_m, 1e-12);
    EXPECT_NEAR(got.y_m, s.y_m, 1e-12);
    EXPECT_NEAR(got.cos_heading, s.cos_heading, 1e-12);
    EXPECT_NEAR(got.speed_mps, s.speed_mps, 1e-12);  // clamped at 0 after the hard braking
  }
}

TEST(ImapPredictor, EqualsEncodeHistoryPlusRolloutWithTheEgoForced) {
  torch::set_num_threads(1);
  auto net = random_net();
  const auto ps = planning_scene(lane_change_scene());
  const int h = 20;
  const auto ego = ego_candidates(ps, {{0.0, 0.0}, {-3.0, 0.1}, {2.0, -0.2}}, h);
  imap::ImapPredictor pred(net);
  pred.prepare(ps, h);
  const auto p = pred.predict(ego);
  ASSERT_EQ(p.states.sizes(), (std::vector<long>{3, 4, h, 5}));
  EXPECT_EQ(pred.calls(), 1);
  EXPECT_EQ(pred.rows(), 3);
  torch::NoGradGuard g;
  for (long m = 0; m < 3; ++m) {
    // Same net, same window, one candidate at a time.
    const auto enc = imap::encode_history(net, ps.scene, ps.current, ps.history_steps);
    imap::RolloutOptions o;
    o.horizon = h;
    o.forced_mask = torch::tensor({{1.0f, 0.0f, 0.0f, 0.0f}});
    o.forced_states = torch::zeros({1, 4, h, 5});
    o.forced_states[0][0] = ego[m];
    const auto direct = imap::rollout(net, enc, o);
    EXPECT_TRUE(torch::allclose(p.states[m], direct.states[0], 1e-5, 1e-5)) << "candidate " << m;
    EXPECT_TRUE(torch::equal(p.states[m][0], ego[m]));  // the ego row is the candidate
  }
  // Mask: the others exist over the horizon, the ego's own row is 0.
  EXPECT_EQ(p.mask.select(1, 0).sum().item<float>(), 0.0f);
  EXPECT_EQ(p.mask.narrow(1, 1, 3).min().item<float>(), 1.0f);
  // Padding rows of a window (absent agents) are masked out of the prediction.
  const auto padded = planning_scene(lane_change_scene(), 50, 6);
  pred.prepare(padded, h);
  const auto pp = pred.predict(ego);
  ASSERT_EQ(pp.states.size(1), 6);
  EXPECT_EQ(pp.mask.narrow(1, 4, 2).abs().sum().item<float>(), 0.0f);
  EXPECT_TRUE(torch::allclose(pp.states.narrow(1, 0, 4), p.states, 1e-5, 1e-5));
}

TEST(ImapPredictor, OthersReactToTheEgoPlanConstantVelocityDoesNot) {
  torch::set_num_threads(1);
  auto net = random_net();
  const auto ps = planning_scene(lane_change_scene());
  const int h = 20;
  // Brake hard vs. speed up and move left towards agent 1 (10 m behind in the left lane).
  const auto ego = ego_candidates(ps, {{-5.0, 0.0}, {3.0, 0.3}}, h);
  imap::ImapPredictor imap_pred(net);
  imap_pred.prepare(ps, h);
  const auto p = imap_pred.predict(ego);
  const auto near = p.states.select(1, 1);  // agent 1, [2, H, 5]
  // Step 1 comes from the history encoding alone: identical for both plans ...
  EXPECT_TRUE(torch::equal(near[0][0], near[1][0]));
  // ... afterwards agent 1 reacts to the ego. The untrained network reacts weakly (sub-millimetre
  // to millimetres), so the threshold is set against float rounding instead: positions of ~10 m
  // in float carry ~1e-6 m of rounding, and the reaction must exceed that a hundredfold and grow
  // along the horizon.
  const auto dpos = (near[0].narrow(-1, 0, 2) - near[1].narrow(-1, 0, 2)).abs().amax(-1);  // [H]
  EXPECT_GT(dpos[h - 1].item<double>(), 1e-4) << "the IMAP prediction of agent 1 does not depend on the ego plan";
  EXPECT_GT(dpos[h - 1].item<double>(), dpos[2].item<double>());
  learning::ConstantVelocityPredictor cv;
  cv.prepare(ps, h);
  const auto c0 = cv.predict(ego.narrow(0, 0, 1)), c1 = cv.predict(ego.narrow(0, 1, 1));
  EXPECT_TRUE(torch::equal(c0.states, c1.states));
  EXPECT_FALSE(cv.reactive());
  learning::LogReplayPredictor log;
  log.prepare(ps, h);
  EXPECT_TRUE(torch::equal(log.predict(ego.narrow(0, 0, 1)).states, log.predict(ego.narrow(0, 1, 1)).states));
}

TEST(ConstantVelocityPredictor, StraightLinesAtCurrentSpeedAndHeading) {
  auto ps = planning_scene(lane_change_scene());
  // Give agent 2 a heading of 0.5 rad and 4 m/s at the current step.
  ps.scene.states[0][2][ps.current] = torch::tensor({25.0f, 0.0f, std::cos(0.5f), std::sin(0.5f), 4.0f});
  learning::ConstantVelocityPredictor cv;
  cv.prepare(ps, 30);
  const auto p = cv.predict(torch::zeros({5, 30, 5}));
  ASSERT_EQ(p.states.sizes(), (std::vector<long>{1, 4, 30, 5}));
  for (int k : {0, 9, 29}) {
    EXPECT_NEAR(p.states[0][2][k][0].item<float>(), 25.0 + 0.4 * (k + 1) * std::cos(0.5), 1e-4);
    EXPECT_NEAR(p.states[0][2][k][1].item<float>(), 0.4 * (k + 1) * std::sin(0.5), 1e-4);
    EXPECT_NEAR(p.states[0][2][k][4].item<float>(), 4.0, 1e-6);
  }
  EXPECT_EQ(p.mask[0][0].sum().item<float>(), 0.0f);
  EXPECT_EQ(p.mask[0][3].sum().item<float>(), 30.0f);
  EXPECT_THROW(cv.predict(torch::zeros({5, 29, 5})), ContractError);
}

TEST(LogReplayPredictor, FollowsTheRecordingAndMasksBeyondIt) {
  const auto ps = planning_scene(lane_change_scene(), /*log_horizon=*/5);  // T = 16
  learning::LogReplayPredictor log;
  log.prepare(ps, 8);
  const auto p = log.predict(torch::zeros({3, 8, 5}));
  ASSERT_EQ(p.states.sizes(), (std::vector<long>{1, 4, 8, 5}));
  EXPECT_TRUE(torch::equal(p.states[0].narrow(1, 0, 5), ps.scene.states[0].narrow(1, 11, 5)));
  // Agent 2 logs 3 m/s: at step k it is at 25 + 0.3 k.
  EXPECT_NEAR(p.states[0][2][4][0].item<float>(), 25.0 + 0.3 * 5, 1e-4);
  EXPECT_EQ(p.mask[0][1].narrow(0, 0, 5).sum().item<float>(), 5.0f);
  EXPECT_EQ(p.mask[0][1].narrow(0, 5, 3).sum().item<float>(), 0.0f);  // beyond the recording
  EXPECT_EQ(p.mask[0][0].sum().item<float>(), 0.0f);                  // the ego's row
}

TEST(ImapPredictor, RejectsAMisusedInterface) {
  auto net = random_net();
  imap::ImapPredictor pred(net);
  EXPECT_THROW(pred.predict(torch::zeros({1, 5, 5})), ContractError);  // before prepare
  auto ps = planning_scene(lane_change_scene());
  pred.prepare(ps, 5);
  EXPECT_THROW(pred.predict(torch::zeros({1, 6, 5})), ContractError);  // wrong horizon
  ps.ego_index = 9;
  EXPECT_THROW(pred.prepare(ps, 5), ContractError);
}

}  // namespace
}  // namespace imapsim::planners
