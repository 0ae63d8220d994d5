#include "learning/torch_unicycle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "env/core/error.h"

namespace imapsim::learning {
namespace {

// Same actions, 50 steps: the torch unicycle reproduces env/dynamics step_unicycle.
void check_equivalence(torch::Dtype dtype, double tol) {
  DynamicsConfig cfg;
  std::vector<AgentState> env_states = {AgentState::from_pose({1.0, 2.0}, 0.3, 8.0),
                                        AgentState::from_pose({-30.0, 5.0}, -2.5, 0.5),
                                        AgentState::from_pose({10.0, -4.0}, 3.0, 15.0)};
  auto t = to_tensor(env_states, dtype);
  for (int k = 0; k < 50; ++k) {
    std::vector<Action> actions;
    for (int i = 0; i < 3; ++i)
      actions.push_back({4.9 * std::sin(0.3 * k + i), 0.99 * std::cos(0.2 * k - i)});  // inside bounds
    auto at = torch::empty({3, 2}, torch::kFloat64);
    for (int i = 0; i < 3; ++i) at[i][0] = actions[i].accel_mps2, at[i][1] = actions[i].yaw_rate_radps;
    for (int i = 0; i < 3; ++i) env_states[i] = step_unicycle(env_states[i], actions[i], cfg);
    t = unicycle_step(t, at.to(dtype), cfg);
    const auto got = to_states(t);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(got[i].x_m, env_states[i].x_m, tol) << "step " << k << " agent " << i;
      EXPECT_NEAR(got[i].y_m, env_states[i].y_m, tol) << "step " << k << " agent " << i;
      EXPECT_NEAR(got[i].cos_heading, env_states[i].cos_heading, tol);
      EXPECT_NEAR(got[i].sin_heading, env_states[i].sin_heading, tol);
      EXPECT_NEAR(got[i].speed_mps, env_states[i].speed_mps, tol);
    }
  }
}

TEST(TorchUnicycle, MatchesEngineOver50StepsInDouble) { check_equivalence(torch::kFloat64, 1e-9); }

TEST(TorchUnicycle, MatchesEngineOver50StepsInFloatTo1e4) { check_equivalence(torch::kFloat32, 1e-4); }

TEST(TorchUnicycle, SpeedClampsAtZeroAndHasGradients) {
  DynamicsConfig cfg;
  auto s = torch::tensor({{0.0, 0.0, 1.0, 0.0, 0.2}, {0.0, 0.0, 1.0, 0.0, 5.0}}, torch::kFloat64);
  auto a = torch::tensor({{-5.0, 0.0}, {1.0, 0.5}}, torch::kFloat64).requires_grad_(true);
  auto n = unicycle_step(s, a, cfg);
  EXPECT_EQ(n[0][kSpeed].item<double>(), 0.0);  // 0.2 - 0.5 clamps to 0: no reversing
  EXPECT_NEAR(n[1][kSpeed].item<double>(), 5.1, 1e-12);
  n.select(-1, kSpeed).sum().backward();
  EXPECT_EQ(a.grad()[0][0].item<double>(), 0.0);            // clamp active: no gradient
  EXPECT_NEAR(a.grad()[1][0].item<double>(), cfg.dt_s, 1e-12);  // dv'/dalpha = dt
}

TEST(TorchUnicycle, BatchedOverLeadingDimensions) {
  DynamicsConfig cfg;
  auto s = torch::rand({4, 3, 5}, torch::kFloat64);
  auto a = torch::rand({4, 3, 2}, torch::kFloat64) - 0.5;
  auto n = unicycle_step(s, a, cfg);
  ASSERT_EQ(n.sizes(), s.sizes());
  auto flat = unicycle_step(s.reshape({12, 5}), a.reshape({12, 2}), cfg);
  EXPECT_TRUE(torch::equal(flat.reshape({4, 3, 5}), n));
}

// With nothing for autograd to record, the float32 step and rollout run as loops over the rows.
// They equal the op path (taken here because an input requires grad) except where ATen's
// vectorised cos and sin round differently from the C library's, and the rollout is the loop
// step repeated bit for bit; float64 stays on the ops.
TEST(TorchUnicycle, TheInferenceLoopEqualsTheOpPath) {
  DynamicsConfig cfg;
  for (const auto dtype : {torch::kFloat32, torch::kFloat64}) {
    SCOPED_TRACE(dtype == torch::kFloat32 ? "float32" : "float64");
    torch::manual_seed(3);
    const auto opts = torch::TensorOptions().dtype(dtype);
    auto s = torch::randn({6, 4, 5}, opts) * 20.0;
    const auto heading = torch::rand({6, 4}, opts) * 6.28;
    s.select(-1, kCos).copy_(torch::cos(heading)), s.select(-1, kSin).copy_(torch::sin(heading));
    s.select(-1, kSpeed).abs_();
    s[0][0][kSpeed] = 0.1;  // brakes into the speed clamp below
    auto a = torch::rand({6, 4, 12, 2}, opts) - 0.5;
    a.select(-1, 0).mul_(10.0), a.select(-1, 1).mul_(2.0);
    a[0][0].select(-1, 0).fill_(-5.0);

    const auto s_grad = s.clone().requires_grad_(true);
    std::vector<torch::Tensor> op;
    auto cur = s_grad;
    for (long k = 0; k < a.size(2); ++k) op.push_back((cur = unicycle_step(cur, a.select(2, k), cfg)).detach());
    const auto op_states = torch::stack(op, 2);
    ASSERT_TRUE(cur.requires_grad());  // the op path ran

    torch::NoGradGuard no_grad;
    const auto loop_states = unicycle_rollout(s, a, cfg);
    ASSERT_EQ(loop_states.sizes(), op_states.sizes());
    EXPECT_EQ(loop_states[0][0][11][kSpeed].item<double>(), 0.0);
    auto step = s;
    for (long k = 0; k < a.size(2); ++k) {
      step = unicycle_step(step, a.select(2, k), cfg);
      ASSERT_TRUE(torch::equal(loop_states.select(2, k), step)) << "step " << k;
    }
    if (dtype == torch::kFloat32) {
      EXPECT_TRUE(torch::allclose(loop_states, op_states, 1e-5, 1e-5))
          << (loop_states - op_states).abs().max().item<double>();
    } else {  // float64 runs the ops either way (the NLLS augmentation's bits stay as recorded)
      EXPECT_TRUE(torch::equal(loop_states, op_states));
    }
  }
  torch::NoGradGuard no_grad;
  // actions must be [..., H, 2] with the states' leading dimensions
  EXPECT_THROW(unicycle_rollout(torch::zeros({3, 5}), torch::zeros({3, 2}), cfg), ContractError);
  EXPECT_THROW(unicycle_rollout(torch::zeros({3, 5}), torch::zeros({2, 4, 2}), cfg), ContractError);
}

// The one constant-velocity prediction: the zero-action unicycle stepped H times, in closed
// form, for any leading dimensions; and a hand-checked case.
TEST(TorchUnicycle, ConstantVelocityRolloutIsTheZeroActionUnicycle) {
  DynamicsConfig cfg;
  const std::vector<AgentState> agents = {AgentState::from_pose({1.0, 2.0}, 0.3, 8.0),
                                          AgentState::from_pose({-30.0, 5.0}, -2.5, 0.5),
                                          AgentState::from_pose({10.0, -4.0}, 3.0, 15.0),
                                          AgentState::from_pose({0.0, 0.0}, 1.2, 0.0)};
  const auto s0 = to_tensor(agents).view({2, 2, 5});  // leading dimensions [B, A]
  const int horizon = 30;
  const auto cv = constant_velocity_rollout(s0, horizon, cfg.dt_s);
  ASSERT_EQ(cv.sizes(), (torch::IntArrayRef{2, 2, horizon, 5}));
  auto stepped = s0.clone();
  const auto zero = torch::zeros({2, 2, 2}, torch::kFloat64);
  for (int k = 0; k < horizon; ++k) {
    stepped = unicycle_step(stepped, zero, cfg);
    EXPECT_LT((cv.select(2, k) - stepped).abs().max().item<double>(), 1e-9) << "step " << k + 1;
  }
  // 8 m/s at heading 0.3 rad for 3 s: 24 m along the heading.
  EXPECT_NEAR(cv[0][0][horizon - 1][kX].item<double>(), 1.0 + 24.0 * std::cos(0.3), 1e-9);
  EXPECT_NEAR(cv[0][0][horizon - 1][kY].item<double>(), 2.0 + 24.0 * std::sin(0.3), 1e-9);
  EXPECT_THROW(constant_velocity_rollout(torch::zeros({3, 4}), 5, 0.1), ContractError);
  EXPECT_THROW(constant_velocity_rollout(s0, 0, 0.1), ContractError);
}

}  // namespace
}  // namespace imapsim::learning
