#include "planners/planner.h"

#include "env/core/error.h"
#include "planners/ego_rollout.h"

namespace imapsim::planners {

torch::Tensor shift_plan(const torch::Tensor& actions, int steps) {
  IMAPSIM_CHECK(actions.dim() == 2 && actions.size(1) == 2 && actions.size(0) >= 1, "plan must be [H, 2], got ",
                actions.sizes());
  IMAPSIM_CHECK(steps >= 0, "shift by ", steps);
  const long h = actions.size(0), s = std::min<long>(steps, h);
  if (s == 0) return actions.clone();
  const auto last = actions[h - 1].unsqueeze(0).expand({s, 2});
  return torch::cat({actions.narrow(0, s, h - s), last}, 0);
}

namespace detail {

void check_problem(const PlanningProblem& p) {
  const auto& s = p.scene.scene;
  IMAPSIM_CHECK(s.states.defined() && s.states.dim() == 4 && s.states.size(0) == 1 && s.states.size(3) == 5,
                "planning scene states must be [1, A, T, 5], got ",
                s.states.defined() ? s.states.sizes() : torch::IntArrayRef{});
  IMAPSIM_CHECK(p.scene.ego_index >= 0 && p.scene.ego_index < p.scene.num_agents(), "ego index ",
                p.scene.ego_index, " of ", p.scene.num_agents(), " agents");
  IMAPSIM_CHECK(p.scene.current >= 0 && p.scene.current < s.states.size(2), "current step ", p.scene.current,
                " outside T = ", s.states.size(2));
  IMAPSIM_CHECK(s.valid[0][p.scene.ego_index][p.scene.current].item<float>() > 0.5f, "the ego (agent ",
                p.scene.ego_index, ") is not valid at the current step ", p.scene.current);
}

torch::Tensor initial_mean(const torch::Tensor& warm, int horizon, const torch::TensorOptions& options) {
  if (!warm.defined()) return torch::zeros({horizon, 2}, options);
  IMAPSIM_CHECK(warm.dim() == 2 && warm.size(0) == horizon && warm.size(1) == 2, "warm start must be [",
                horizon, ", 2], got ", warm.sizes());
  return warm.detach().to(options);
}

RewardTerms score(const MpcConfig& c, const PlanningProblem& p, const torch::Tensor& ego_states,
                  const torch::Tensor& ego_actions, const Prediction& pred) {
  JointTrajectories j;
  j.ego_states = ego_states;
  j.ego_actions = ego_actions;
  j.ego_size = p.scene.agent_sizes()[p.scene.ego_index];
  j.agent_states = pred.states;
  j.agent_mask = pred.mask;
  j.agent_sizes = p.scene.agent_sizes();
  return evaluate_reward(c.weights, p.reward, j);
}

PlanResult finish(const MpcConfig& c, const PlanningProblem& p, Predictor& predictor, const torch::Tensor& actions,
                  const Cem& cem) {
  PlanResult r;
  r.actions = actions.clone();
  const auto states = rollout_ego(p.scene.ego_state0(), r.actions.unsqueeze(0), c.cem.dynamics);
  r.ego_states = states[0];
  r.prediction = predictor.predict(states);
  r.reward = score(c, p, states, r.actions.unsqueeze(0), r.prediction);
  r.record = cem.record();
  r.best_sample = cem.best_sample();
  r.best_sample_reward = cem.best_reward();
  r.last_samples = cem.last_samples();
  r.predictor_calls = predictor.calls();
  r.predictor_rows = predictor.rows();
  return r;
}

}  // namespace detail
}  // namespace imapsim::planners
