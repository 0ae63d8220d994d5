#pragma once
// The planners' common interface, designed for a receding-horizon controller:
//   PlanResult r = planner.plan(problem, warm_start);   // r.actions [H, 2]
//   apply r.actions[0]; next warm start = shift_plan(r.actions, 1).
// A planner owns a Predictor (learning/predictor.h: how the others move given an ego plan) and a
// CEM; the problem carries the world tensors of this step and the reward's scene context. Everything runs
// without autograd (CEM is derivative-free, appendix D).
#include <memory>
#include <string_view>
#include <vector>

#include <torch/torch.h>

#include "planners/cem.h"
#include "learning/predictor.h"
#include "planners/reward.h"

namespace imapsim::planners {

struct PlanningProblem {
  learning::PredictionScene scene;
  RewardContext reward;
};

// Settings every CEM-based planner shares.
struct MpcConfig {
  int horizon = 50;  // steps of dt (paper: 5 s)
  CemConfig cem;
  RewardWeights weights;
  // Seeds the planner's CEM generator once, at construction: a sequence of plan() calls is
  // reproducible for a seed (and a torch thread count), each plan drawing fresh samples.
  std::uint64_t seed = 0;
  // With a reference path in the problem, every plan's CEM starts from the pure-pursuit guess
  // along it (planners/reference_guess.h) instead of the warm start when the guess scores higher.
  bool reference_guess = true;
  // Return the better of the CEM's final mean and the best sample it scored. The paper returns
  // the mean; but the mean of the elites blends them, and when one candidate is far better
  // than the rest (the reference guess in a bend) the blend can lose it for good.
  bool keep_best_sample = true;
};

struct PlanResult {
  torch::Tensor actions;     // [H, 2] the plan (the CEM's final mean or best sample, MpcConfig), inside the bounds
  torch::Tensor ego_states;  // [H, 5] the ego's states under `actions`, steps 1..H
  // The others for the returned plan ([1, A, H, 5], mask [1, A, H]): reacting to it when the
  // predictor is reactive (one more rollout after the search, as Algorithms 1 and 2 end).
  learning::Prediction prediction;
  RewardTerms reward;        // of the returned plan against `prediction`, each [1]
  CemRecord record;          // one entry per CEM iteration, in order
  torch::Tensor best_sample; // [H, 2] best candidate scored during the search
  torch::Tensor last_samples;  // [M, H, 2] the candidates of the last CEM iteration
  double best_sample_reward = 0.0;
  long predictor_calls = 0;  // predict() calls, the final one included
  long predictor_rows = 0;   // candidate rows those calls rolled out
  double wall_s = 0.0;
  double total_reward() const { return reward.total.item<double>(); }
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string_view name() const = 0;
  virtual const MpcConfig& config() const = 0;
  // warm_start [H, 2] (e.g. shift_plan of the previous plan); undefined: zeros.
  virtual PlanResult plan(const PlanningProblem& problem, const torch::Tensor& warm_start = {}) = 0;
};

// Receding-horizon warm start: drops the first `steps` actions and repeats the last one at the
// end, keeping the length.
torch::Tensor shift_plan(const torch::Tensor& actions, int steps = 1);

namespace detail {
// The CEM's start: the warm start (checked [H, 2], converted to `options`) or zeros.
torch::Tensor initial_mean(const torch::Tensor& warm_start, int horizon, const torch::TensorOptions& options);
// Resets `cem` to its start: initial_mean, or with config.reference_guess and a reference in
// the problem, the reference guess where that scores higher (one predictor call of 2 rows;
// `predictor` must be prepared). Returns the prediction for the start it chose ([1, A, H, 5]
// states and [1, A, H] mask, the row of that call), or an undefined one when no guess ran.
learning::Prediction start_search(Cem& cem, const MpcConfig& config, const PlanningProblem& problem,
                                  const torch::Tensor& warm_start, learning::Predictor& predictor);
// Scores ego candidates (states, actions) against a prediction.
RewardTerms score(const MpcConfig& config, const PlanningProblem& problem, const torch::Tensor& ego_states,
                  const torch::Tensor& ego_actions, const learning::Prediction& prediction);
// Final rollout and reward of the plan: `actions` (the search's result) or, with
// config.keep_best_sample, the CEM's best sample where that scores higher; plus the search
// diagnostics.
PlanResult finish(const MpcConfig& config, const PlanningProblem& problem, learning::Predictor& predictor,
                  const torch::Tensor& actions, const Cem& cem);
void check_problem(const PlanningProblem& problem);
}  // namespace detail

}  // namespace imapsim::planners
