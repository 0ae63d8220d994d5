#pragma once
// The SAMPP*(plan) baseline's prediction for the planners (the paper's non-interactive planner
// that still conditions on the ego plan): every candidate's ego states are written into the
// ego's future slots of the scene and the model's decoder predicts the others' positions given
// that plan. It is not reactive in the IMAP sense (no closed loop; the others do not affect one
// another's future through the dynamics) but it does depend on the plan, so ILF calls it per
// iteration. Headings and speeds come from the positions' finite differences (the reward needs
// them only for the adversarial speed and the collision boxes). Beyond the model's horizon (3 s)
// each agent continues at its last predicted velocity.
#include <memory>

#include "agents/sampp/sampp_model.h"
#include "planners/predictor.h"

namespace imapsim::planners {

class SamppPlanPredictor final : public Predictor {
 public:
  // `net` must be the plan variant (SamppVariant::kPlan); dt of the scene's steps.
  SamppPlanPredictor(sampp::SamppNet net, double dt_s = 0.1);

  std::string_view name() const override { return "sampp_plan"; }
  bool reactive() const override { return true; }  // depends on the plan (see above)
  void prepare(const PlanningScene& scene, int horizon) override;
  Prediction predict(const torch::Tensor& ego_states) override;

 private:
  sampp::SamppNet net_;
  double dt_s_;
  int horizon_ = 0;
  PlanningScene scene_;
};

}  // namespace imapsim::planners
