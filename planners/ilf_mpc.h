#pragma once
// Iterative leader-follower MPC (paper section 4.1, Algorithm 1). Every CEM iteration:
//   A^e ~ N(a^e)                       M candidate action sequences
//   S^e = RolloutEgoVehicle(s0, A^e)   their unicycle states
//   S^-e = predictor(S^e)              the others for every candidate, in one batched call
//                                      (IMAP: one rollout of M scenes with the ego forced)
//   a^e = mean of the k best under the reward
// then one more prediction for the final plan. With a non-reactive predictor (constant
// velocity, log replay) this is the non-interactive baseline with the same CEM and reward, and
// the prediction is computed once per plan instead of once per iteration.
#include <memory>

#include "planners/planner.h"

namespace imapsim::planners {

struct IlfConfig {
  MpcConfig mpc;
  int iterations = 30;  // CEM iterations (paper: 30)
};

class IlfMpc final : public Planner {
 public:
  IlfMpc(const IlfConfig& config, std::shared_ptr<learning::Predictor> predictor);

  std::string_view name() const override { return predictor_->reactive() ? "ilf_mpc" : "mpc"; }
  const MpcConfig& config() const override { return config_.mpc; }
  const learning::Predictor& predictor() const { return *predictor_; }
  PlanResult plan(const PlanningProblem& problem, const torch::Tensor& warm_start = {}) override;

 private:
  IlfConfig config_;
  std::shared_ptr<learning::Predictor> predictor_;
  Cem cem_;
};

}  // namespace imapsim::planners
