#include "planners/ibr_mpc.h"

#include <chrono>

#include "env/core/error.h"
#include "planners/ego_rollout.h"

namespace imapsim::planners {

IbrMpc::IbrMpc(const IbrConfig& config, std::shared_ptr<learning::Predictor> predictor)
    : config_(config), predictor_(std::move(predictor)), cem_(config.mpc.cem, config.mpc.seed) {
  IMAPSIM_CHECK(predictor_ != nullptr, "IbrMpc needs a predictor");
  IMAPSIM_CHECK(config.outer_iterations >= 1 && config.cem_iterations >= 1, "IBR-MPC iterations ",
                config.outer_iterations, " x ", config.cem_iterations);
  IMAPSIM_CHECK(config.mpc.horizon >= 1, "IBR-MPC horizon ", config.mpc.horizon);
}

PlanResult IbrMpc::plan(const PlanningProblem& problem, const torch::Tensor& warm_start) {
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  detail::check_problem(problem);
  const auto& mpc = config_.mpc;
  predictor_->reset_counters();
  predictor_->prepare(problem.scene, mpc.horizon);
  // The first best response is to the prediction for the search's start, which start_search
  // has already computed when it chose between the warm start and the reference guess.
  learning::Prediction fixed = detail::start_search(cem_, mpc, problem, warm_start, *predictor_);
  const auto s0 = problem.scene.ego_state0();

  for (int outer = 0; outer < config_.outer_iterations; ++outer) {
    // A non-reactive prediction does not change with the plan: computed once.
    if ((predictor_->reactive() && outer > 0) || !fixed.states.defined()) {
      const auto plan_states = rollout_ego(s0, cem_.mean().unsqueeze(0), mpc.cem.dynamics);
      fixed = predictor_->predict(plan_states);  // [1, A, H, 5]: broadcast over the M samples
    }
    if (outer > 0 && config_.reset_std_each_outer) cem_.reset_std();
    auto objective = [&](const torch::Tensor& samples) {
      const auto states = rollout_ego(s0, samples, mpc.cem.dynamics);
      return detail::score(mpc, problem, states, samples, fixed).total;
    };
    for (int i = 0; i < config_.cem_iterations; ++i) cem_.step(objective);
  }

  auto r = detail::finish(mpc, problem, *predictor_, cem_.mean(), cem_);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace imapsim::planners
