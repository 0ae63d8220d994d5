#pragma once
// Iterative best-response MPC (paper section 4.2, Algorithm 2). Every outer iteration:
//   s^e = RolloutEgoVehicle(s0, a^e)      the current plan's states
//   s^-e = predictor(s^e)                 the others' best response to it (one rollout, M = 1)
//   `cem_iterations` CEM iterations of the ego against those fixed trajectories
// then one more prediction for the final plan. Fewer policy rollouts than ILF-MPC (batch 1, not
// M), more CEM iterations for the same quality (the paper's observation).
#include <memory>

#include "planners/planner.h"

namespace imapsim::planners {

struct IbrConfig {
  MpcConfig mpc;
  int outer_iterations = 30;  // best-response iterations (paper: 30)
  int cem_iterations = 1;     // CEM iterations per outer iteration (paper: 1)
  // Restart the CEM std at every outer iteration (true) or carry it on (false, the default:
  // Algorithm 2 carries only the mean a^e, but one CEM iteration per outer iteration never
  // narrows the search with a reset std).
  bool reset_std_each_outer = false;
};

class IbrMpc final : public Planner {
 public:
  IbrMpc(const IbrConfig& config, std::shared_ptr<learning::Predictor> predictor);

  std::string_view name() const override { return "ibr_mpc"; }
  const MpcConfig& config() const override { return config_.mpc; }
  const learning::Predictor& predictor() const { return *predictor_; }
  PlanResult plan(const PlanningProblem& problem, const torch::Tensor& warm_start = {}) override;

 private:
  IbrConfig config_;
  std::shared_ptr<learning::Predictor> predictor_;
  Cem cem_;
};

}  // namespace imapsim::planners
