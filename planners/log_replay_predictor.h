#pragma once
// Non-interactive baseline: the others follow their recorded future (steps current + 1 ..
// current + H of the scene tensors). Steps beyond the recording, or where an agent's log is
// invalid, are masked out (mask 0), so they add no reward. Ignores the ego plan.
#include "planners/predictor.h"

namespace imapsim::planners {

class LogReplayPredictor final : public Predictor {
 public:
  std::string_view name() const override { return "log_replay"; }
  bool reactive() const override { return false; }
  void prepare(const PlanningScene& scene, int horizon) override;
  // Returns [1, A, H, 5] whatever M is.
  Prediction predict(const torch::Tensor& ego_states) override;

 private:
  Prediction prediction_;
};

}  // namespace imapsim::planners
