#pragma once
// SAMPP* and SAMPP*(plan) as predictors. predict_all: the decoder's positions of every agent
// from the scene as given (for SAMPP*(plan), the ego's future slots of the scene are the plan it
// reads: the prediction table gives it the logged future). predict (SAMPP*(plan) only, the
// paper's non-interactive planner that still conditions on the ego plan): every candidate's ego
// states are written into the ego's future slots and the decoder predicts the others given that
// plan. It is not reactive in the IMAP sense (no closed loop; the others do not affect one
// another's future through the dynamics) but it does depend on the plan, so ILF calls it per
// iteration. Headings and speeds come from the positions' finite differences (the reward needs
// them only for the adversarial speed and the collision boxes). Beyond the model's horizon (3 s)
// each agent continues at its last predicted velocity.
#include <memory>

#include "agents/sampp/sampp.h"
#include "agents/sampp/sampp_model.h"
#include "learning/predictor.h"

namespace imapsim::sampp {

class SamppPredictor final : public learning::Predictor {
 public:
  // dt of the scene's steps. A loaded model file's window is the predictor's trained_window().
  explicit SamppPredictor(std::shared_ptr<const LoadedSampp> model, double dt_s = 0.1);
  explicit SamppPredictor(SamppNet net, double dt_s = 0.1);

  std::string_view name() const override { return plan_ ? "sampp_plan" : "sampp"; }
  bool reactive() const override { return plan_; }  // depends on the plan (see above)
  const learning::WindowConfig* trained_window() const override { return model_ ? &model_->window : nullptr; }
  void prepare(const learning::PredictionScene& scene, int horizon) override;
  learning::Prediction predict_all() override;
  learning::Prediction predict(const torch::Tensor& ego_states) override;

 private:
  // Decoder positions of `batch` -> states over the horizon, mask of the agents present now.
  learning::Prediction decode(const learning::SceneTensors& batch);

  std::shared_ptr<const LoadedSampp> model_;  // null when built from a bare network
  SamppNet net_;
  bool plan_ = false;
  double dt_s_;
  int horizon_ = 0;
  learning::PredictionScene scene_;
};

// Adds "sampp" and "sampp_plan" (learning::make_predictor with the model file) to the predictor
// registry; "sampp_plan" rejects a model of the other variant. Idempotent.
void register_sampp_predictors();

// Adds every learned predictor (imap, sampp, sampp_plan) once per process: what the planners and
// the prediction table call before building a predictor by name.
void register_learned_predictors();

}  // namespace imapsim::sampp
