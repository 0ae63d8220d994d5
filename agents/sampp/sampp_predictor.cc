#include "agents/sampp/sampp_predictor.h"

#include <mutex>

#include "agents/imap/imap_predictor.h"

#include "env/core/error.h"
#include "learning/torch_unicycle.h"

namespace imapsim::sampp {

SamppPredictor::SamppPredictor(SamppNet net, double dt_s) : net_(std::move(net)), dt_s_(dt_s) {
  IMAPSIM_CHECK(net_, "SamppPredictor: no network");
  plan_ = net_->config().variant == SamppVariant::kPlan;
  net_->eval();
}

SamppPredictor::SamppPredictor(std::shared_ptr<const LoadedSampp> model, double dt_s)
    : SamppPredictor(model ? model->net : SamppNet{nullptr}, dt_s) {
  model_ = std::move(model);
}

void SamppPredictor::prepare(const learning::PredictionScene& ps, int horizon) {
  IMAPSIM_CHECK(ps.scene.states.dim() == 4 && ps.scene.states.size(0) >= 1,
                "a prediction scene holds [B >= 1, A, T, 5] states, got ", ps.scene.states.sizes());
  IMAPSIM_CHECK(horizon >= 1, "horizon ", horizon);
  if (plan_)
    IMAPSIM_CHECK(ps.ego_index == 0, "SAMPP*(plan) reads the ego's plan from row 0; the ego is row ", ps.ego_index);
  const int model_h = net_->config().horizon;
  if (plan_ && ps.scene.states.size(2) < ps.current + 1 + model_h)
    IMAPSIM_FAIL(name(), " predictor: the scene has ", ps.scene.states.size(2) - ps.current - 1,
                 " future steps; the model needs ", model_h);
  scene_ = ps;
  horizon_ = horizon;
}

learning::Prediction SamppPredictor::decode(const learning::SceneTensors& batch) {
  const int c = scene_.current, model_h = net_->config().horizon;
  const auto pos = predict_positions(net_, batch, c);  // [N, A, model_h, 2]
  // Positions -> states; the step before the first prediction is the current state.
  auto p_prev = torch::cat({batch.states.select(2, c).narrow(-1, 0, 2).unsqueeze(2), pos.narrow(2, 0, model_h - 1)}, 2);
  auto d = pos - p_prev;                                                           // [N, A, h, 2]
  auto speed = d.norm(2, -1, true) / dt_s_;
  auto heading0 = batch.states.select(2, c).narrow(-1, 2, 2).unsqueeze(2);         // cos, sin now
  auto unit = torch::where(speed > 0.1, d / (speed * dt_s_).clamp_min(1e-6), heading0.expand_as(d));
  auto states = torch::cat({pos, unit, speed}, -1);                               // [N, A, h, 5]
  if (horizon_ > model_h) {  // constant velocity past the model's horizon
    const auto last = states.select(2, model_h - 1);  // [N, A, 5]
    states = torch::cat({states, learning::constant_velocity_rollout(last, horizon_ - model_h, dt_s_)}, 2);
  } else {
    states = states.narrow(2, 0, horizon_);
  }
  learning::Prediction out;
  out.states = states.contiguous();
  const long n = states.size(0), a = states.size(1);
  out.mask = batch.valid.select(2, c).expand({n, a}).unsqueeze(-1).expand({n, a, horizon_}).contiguous();
  return out;
}

learning::Prediction SamppPredictor::predict_all() {
  IMAPSIM_CHECK(scene_.scene.states.defined(), "SamppPredictor::predict_all before prepare");
  torch::NoGradGuard no_grad;
  return decode(scene_.scene);
}

learning::Prediction SamppPredictor::predict(const torch::Tensor& ego_states) {
  IMAPSIM_CHECK(scene_.scene.states.defined(), "SamppPredictor::predict before prepare");
  if (!plan_)
    IMAPSIM_FAIL("sampp predictor: the model is the '", to_string(net_->config().variant),
                 "' variant; planning needs the plan variant (imapsim train --model sampp_plan)");
  IMAPSIM_CHECK(scene_.scene.states.size(0) == 1, "SamppPredictor::predict plans in one scene (B = 1), got ",
                scene_.scene.states.size(0));
  IMAPSIM_CHECK(ego_states.dim() == 3 && ego_states.size(1) == horizon_ && ego_states.size(2) == 5,
                "ego states must be [M, ", horizon_, ", 5], got ", ego_states.sizes());
  torch::NoGradGuard no_grad;
  const long m = ego_states.size(0);
  const int c = scene_.current, model_h = net_->config().horizon;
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
  // decode's mask is the agents present now (the plan's slots were made valid above only for
  // the decoder's future input, not at the current step); the ego is the plan, not a prediction.
  learning::Prediction out = decode(batch);
  out.mask.select(1, 0).zero_();
  return out;
}

void register_sampp_predictors() {
  learning::register_predictor("sampp", [](const learning::PredictorOptions& o) -> std::shared_ptr<learning::Predictor> {
    return std::make_shared<SamppPredictor>(std::make_shared<const LoadedSampp>(load_sampp(o.model_file)), o.dt_s);
  });
  learning::register_predictor("sampp_plan", [](const learning::PredictorOptions& o) -> std::shared_ptr<learning::Predictor> {
    auto model = std::make_shared<const LoadedSampp>(load_sampp(o.model_file));
    if (model->config.variant != SamppVariant::kPlan)
      IMAPSIM_FAIL("sampp_plan predictor: the model is the '", to_string(model->config.variant),
                   "' variant; it needs the plan variant (imapsim train --model sampp_plan)");
    return std::make_shared<SamppPredictor>(std::move(model), o.dt_s);
  });
}

void register_learned_predictors() {
  static std::once_flag once;
  std::call_once(once, [] {
    imap::register_imap_predictor();
    register_sampp_predictors();
  });
}

}  // namespace imapsim::sampp
