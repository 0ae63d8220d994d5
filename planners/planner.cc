#include "planners/planner.h"

#include "env/core/error.h"
#include "planners/ego_rollout.h"
#include "planners/reference_guess.h"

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

learning::Prediction start_search(Cem& cem, const MpcConfig& c, const PlanningProblem& p, const torch::Tensor& warm,
                                  learning::Predictor& predictor) {
  const auto opts = p.scene.scene.states.options();
  auto mean = initial_mean(warm, c.horizon, opts);
  learning::Prediction chosen;
  if (c.reference_guess && p.reward.reference.defined() && p.reward.reference.size(0) >= 2) {
    const std::optional<double> speed =
        c.weights.speed > 0.0 ? std::optional<double>(c.weights.target_speed_mps) : std::nullopt;
    const auto guess = reference_guess(p.scene.ego_state0(), p.reward.reference, c.horizon, speed, c.cem.dynamics);
    // Both inside the bounds (the guess already is): Cem::reset clamps its mean, so the row picked
    // below is exactly the search's start.
    const auto both = torch::stack({Cem::clamp_to_bounds(mean, c.cem.dynamics),
                                    Cem::clamp_to_bounds(guess.to(opts), c.cem.dynamics)});
    const auto states = rollout_ego(p.scene.ego_state0(), both, c.cem.dynamics);
    const auto pred = predictor.predict(states);
    const auto total = score(c, p, states, both, pred).total;
    const long pick = total[1].item<double>() > total[0].item<double>() ? 1 : 0;  // ties keep the warm start
    if (pick == 1) mean = both[1];
    // (A prediction of one row is the same for both and broadcasts over the candidates.)
    if (pred.states.defined() && pred.states.size(0) == 2) {
      chosen.states = pred.states.narrow(0, pick, 1);
      if (pred.mask.defined()) chosen.mask = pred.mask.size(0) == 2 ? pred.mask.narrow(0, pick, 1) : pred.mask;
    }
  }
  cem.reset(mean);
  return chosen;
}

RewardTerms score(const MpcConfig& c, const PlanningProblem& p, const torch::Tensor& ego_states,
                  const torch::Tensor& ego_actions, const learning::Prediction& pred) {
  JointTrajectories j;
  j.ego_states = ego_states;
  j.ego_actions = ego_actions;
  j.ego_size = p.scene.agent_sizes()[p.scene.ego_index];
  j.agent_states = pred.states;
  j.agent_mask = pred.mask;
  j.agent_sizes = p.scene.agent_sizes();
  return evaluate_reward(c.weights, p.reward, j);
}

PlanResult finish(const MpcConfig& c, const PlanningProblem& p, learning::Predictor& predictor, const torch::Tensor& actions,
                  const Cem& cem) {
  // The candidates for the returned plan: the search's result and, with keep_best_sample, the
  // best sample it scored, rolled out together (one predictor call of 1 or 2 rows).
  const bool with_best = c.keep_best_sample && cem.best_sample().defined();
  const auto candidates =
      with_best ? torch::stack({actions, cem.best_sample().to(actions.options())}) : actions.unsqueeze(0);
  const auto states = rollout_ego(p.scene.ego_state0(), candidates, c.cem.dynamics);
  const learning::Prediction pred = predictor.predict(states);
  const RewardTerms terms = score(c, p, states, candidates, pred);
  // Ties keep the search's result.
  const long pick = with_best && terms.total[1].item<double>() > terms.total[0].item<double>() ? 1 : 0;
  const auto row = [&](const torch::Tensor& t) { return t.size(0) == 1 ? t : t.narrow(0, pick, 1); };
  PlanResult r;
  r.actions = candidates[pick].clone();
  r.ego_states = states[pick];
  r.prediction.states = row(pred.states);
  r.prediction.mask = row(pred.mask);
  r.reward = {row(terms.proximity), row(terms.heading), row(terms.action), row(terms.lane), row(terms.collision),
              row(terms.offroad),   row(terms.speed),   row(terms.adversarial), row(terms.total)};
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
