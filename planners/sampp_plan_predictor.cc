#include "planners/sampp_plan_predictor.h"

#include "learning/torch_unicycle.h"

#include "agents/sampp/sampp.h"
#include "env/core/error.h"

namespace imapsim::planners {

SamppPlanPredictor::SamppPlanPredictor(sampp::SamppNet net, double dt_s) : net_(std::move(net)), dt_s_(dt_s) {
  IMAPSIM_CHECK(net_, "SamppPlanPredictor: no network");
  if (net_->config().variant != sampp::SamppVariant::kPlan)
    IMAPSIM_FAIL("sampp_plan predictor: the model is the '", sampp::to_string(net_->config().variant),
                 "' variant; it needs the plan variant (imapsim train --model sampp_plan)");
  net_->eval();
}

void SamppPlanPredictor::prepare(const PlanningScene& ps, int horizon) {
  IMAPSIM_CHECK(ps.scene.states.dim() == 4 && ps.scene.states.size(0) == 1,
                "a planning scene holds one scene (B = 1), got states ", ps.scene.states.sizes());
  IMAPSIM_CHECK(horizon >= 1, "horizon ", horizon);
  IMAPSIM_CHECK(ps.ego_index == 0, "SAMPP*(plan) reads the ego's plan from row 0; the ego is row ", ps.ego_index);
  const int model_h = net_->config().horizon;
  if (ps.scene.states.size(2) < ps.current + 1 + model_h)
    IMAPSIM_FAIL("sampp_plan predictor: the planning scene has ", ps.scene.states.size(2) - ps.current - 1,
                 " future steps; the model needs ", model_h);
  scene_ = ps;
  horizon_ = horizon;
}

Prediction SamppPlanPredictor::predict(const torch::Tensor& ego_states) {
  IMAPSIM_CHECK(scene_.scene.states.defined(), "SamppPlanPredictor::predict before prepare");
  IMAPSIM_CHECK(ego_states.dim() == 3 && ego_states.size(1) == horizon_ && ego_states.size(2) == 5,
                "ego states must be [M, ", horizon_, ", 5], got ", ego_states.sizes());
  torch::NoGradGuard no_grad;
  const long m = ego_states.size(0);
  const int c = scene_.current, model_h = net_->config().horizon;
  const long a = scene_.scene.states.size(1);
  learning::SceneTensors batch;
  batch.states = scene_.scene.states.expand({m, -1, -1, -1}).clone();
  batch.valid = scene_.scene.valid.expand({m, -1, -1}).clone();
  batch.attr = scene_.scene.attr.expand({m, -1, -1});
  batch.map_points = scene_.scene.map_points.expand({m, -1, -1, -1});
  batch.map_mask = scene_.scene.map_mask.expand({m, -1, -1});
  // The plan in the ego's future slots (held at its last state where the plan is shorter).
  const long given = std::min<long>(horizon_, model_h);
  auto ego_future = batch.states.select(1, 0).narrow(1, c + 1, model_h);
  ego_future.narrow(1, 0, given).copy_(ego_states.narrow(1, 0, given).to(batch.states.dtype()));
  if (given < model_h)
    ego_future.narrow(1, given, model_h - given).copy_(ego_states.select(1, given - 1).unsqueeze(1).expand({m, model_h - given, 5}));
  batch.valid.select(1, 0).narrow(1, c + 1, model_h).fill_(1.0f);
  count(m);

  const auto pos = sampp::predict_positions(net_, batch, c);  // [M, A, model_h, 2]
  // Positions -> states; the step before the first prediction is the current state.
  auto p_prev = torch::cat({batch.states.select(2, c).narrow(-1, 0, 2).unsqueeze(2), pos.narrow(2, 0, model_h - 1)}, 2);
  auto d = pos - p_prev;                                                           // [M, A, h, 2]
  auto speed = d.norm(2, -1, true) / dt_s_;
  auto heading0 = batch.states.select(2, c).narrow(-1, 2, 2).unsqueeze(2);         // cos, sin now
  auto unit = torch::where(speed > 0.1, d / (speed * dt_s_).clamp_min(1e-6), heading0.expand_as(d));
  auto states = torch::cat({pos, unit, speed}, -1);                               // [M, A, h, 5]
  if (horizon_ > model_h) {  // constant velocity past the model's horizon
    const auto last = states.select(2, model_h - 1);  // [M, A, 5]
    states = torch::cat({states, learning::constant_velocity_rollout(last, horizon_ - model_h, dt_s_)}, 2);
  } else {
    states = states.narrow(2, 0, horizon_);
  }
  Prediction out;
  out.states = states.contiguous();
  auto present = scene_.scene.valid.select(2, c).expand({m, a}).clone();           // [M, A]
  present.select(1, 0).zero_();
  out.mask = present.unsqueeze(-1).expand({m, a, horizon_}).contiguous();
  return out;
}

}  // namespace imapsim::planners
