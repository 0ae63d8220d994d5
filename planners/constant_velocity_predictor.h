#pragma once
// Non-interactive baseline: every other agent keeps its current speed and heading (the
// constant-velocity prediction of the data README, along the box heading as the policy's state
// has it). Ignores the ego plan.
#include "planners/predictor.h"

namespace imapsim::planners {

class ConstantVelocityPredictor final : public Predictor {
 public:
  explicit ConstantVelocityPredictor(double dt_s = 0.1) : dt_s_(dt_s) {}
  std::string_view name() const override { return "constant_velocity"; }
  bool reactive() const override { return false; }
  void prepare(const PlanningScene& scene, int horizon) override;
  // Returns [1, A, H, 5] whatever M is.
  Prediction predict(const torch::Tensor& ego_states) override;

 private:
  double dt_s_;
  Prediction prediction_;
};

}  // namespace imapsim::planners
