#include "planners/ilf_mpc.h"

#include <chrono>

#include "env/core/error.h"
#include "planners/ego_rollout.h"

namespace imapsim::planners {

IlfMpc::IlfMpc(const IlfConfig& config, std::shared_ptr<learning::Predictor> predictor)
    : config_(config), predictor_(std::move(predictor)), cem_(config.mpc.cem, config.mpc.seed) {
  IMAPSIM_CHECK(predictor_ != nullptr, "IlfMpc needs a predictor");
  IMAPSIM_CHECK(config.iterations >= 1, "ILF-MPC iterations ", config.iterations);
  IMAPSIM_CHECK(config.mpc.horizon >= 1, "ILF-MPC horizon ", config.mpc.horizon);
}

PlanResult IlfMpc::plan(const PlanningProblem& problem, const torch::Tensor& warm_start) {
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  detail::check_problem(problem);
  const auto& mpc = config_.mpc;
  predictor_->reset_counters();
  predictor_->prepare(problem.scene, mpc.horizon);
  detail::start_search(cem_, mpc, problem, warm_start, *predictor_);
  const auto s0 = problem.scene.ego_state0();

  learning::Prediction fixed;  // the non-reactive prediction, computed on first use
  auto objective = [&](const torch::Tensor& samples) {
    const auto states = rollout_ego(s0, samples, mpc.cem.dynamics);
    if (predictor_->reactive()) return detail::score(mpc, problem, states, samples, predictor_->predict(states)).total;
    if (!fixed.states.defined()) fixed = predictor_->predict(states);
    return detail::score(mpc, problem, states, samples, fixed).total;
  };
  for (int i = 0; i < config_.iterations; ++i) cem_.step(objective);

  auto r = detail::finish(mpc, problem, *predictor_, cem_.mean(), cem_);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace imapsim::planners
