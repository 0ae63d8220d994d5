#pragma once
// The two rule-based predictors: constant velocity (the table's and the planners' baseline,
// learning::constant_velocity_rollout) and log replay (the recorded future). Neither depends on
// the ego plan.
#include "learning/predictor.h"

namespace imapsim::learning {

// A predictor whose futures do not depend on the ego plan: prepare() computes every agent's
// once; predict() hands out the same [1, A, H, 5] for any M candidates, the ego's row masked.
class PlanIndependentPredictor : public Predictor {
 public:
  bool reactive() const final { return false; }
  Prediction predict_all() final;
  Prediction predict(const torch::Tensor& ego_states) final;

 protected:
  // Checks the scene's shape and the horizon (ContractError).
  static void check_scene(const PredictionScene& scene, int horizon);
  void set_prediction(Prediction all, int ego_index) { all_ = std::move(all), ego_ = ego_index; }

 private:
  Prediction all_;
  int ego_ = 0;
};

// Straight lines at each agent's current speed and heading; every agent present now exists
// over the whole horizon.
class ConstantVelocityPredictor final : public PlanIndependentPredictor {
 public:
  explicit ConstantVelocityPredictor(double dt_s = 0.1) : dt_s_(dt_s) {}
  std::string_view name() const override { return "constant_velocity"; }
  void prepare(const PredictionScene& scene, int horizon) override;

 private:
  double dt_s_;
};

// The others follow their recorded future (steps current + 1 .. current + H of the scene
// tensors). Steps beyond the recording, or where an agent's log is invalid, are masked out
// (mask 0), so they add no reward; only agents present now exist (DESIGN section 3), as in the
// policy's rollout.
class LogReplayPredictor final : public PlanIndependentPredictor {
 public:
  std::string_view name() const override { return "log_replay"; }
  void prepare(const PredictionScene& scene, int horizon) override;
};

}  // namespace imapsim::learning
