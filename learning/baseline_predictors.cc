#include "learning/baseline_predictors.h"

#include <algorithm>

#include "env/core/error.h"
#include "learning/torch_unicycle.h"

namespace imapsim::learning {

void PlanIndependentPredictor::check_scene(const PredictionScene& ps, int horizon) {
  IMAPSIM_CHECK(ps.scene.states.dim() == 4 && ps.scene.states.size(0) >= 1,
                "a prediction scene holds [B >= 1, A, T, 5] states, got ", ps.scene.states.sizes());
  IMAPSIM_CHECK(ps.current >= 0 && ps.current < ps.scene.states.size(2), "current step ", ps.current, " of ",
                ps.scene.states.size(2));
  IMAPSIM_CHECK(ps.ego_index >= 0 && ps.ego_index < ps.num_agents(), "ego index ", ps.ego_index, " of ",
                ps.num_agents(), " agents");
  IMAPSIM_CHECK(horizon >= 1, "horizon ", horizon);
}

Prediction PlanIndependentPredictor::predict_all() {
  IMAPSIM_CHECK(all_.states.defined(), name(), "::predict_all before prepare");
  return all_;
}

Prediction PlanIndependentPredictor::predict(const torch::Tensor& ego_states) {
  IMAPSIM_CHECK(all_.states.defined(), name(), "::predict before prepare");
  IMAPSIM_CHECK(all_.states.size(0) == 1, name(), "::predict plans in one scene (B = 1), got ", all_.states.size(0));
  IMAPSIM_CHECK(ego_states.dim() == 3 && ego_states.size(1) == all_.states.size(2),
                "ego states must be [M, ", all_.states.size(2), ", 5], got ", ego_states.sizes());
  count(1);
  Prediction p;
  p.states = all_.states;
  p.mask = all_.mask.clone();
  p.mask[0][ego_].zero_();
  return p;
}

void ConstantVelocityPredictor::prepare(const PredictionScene& ps, int horizon) {
  check_scene(ps, horizon);
  const auto s0 = ps.scene.states.select(2, ps.current);  // [B, A, 5]
  const auto valid = ps.scene.valid.select(2, ps.current);  // [B, A]
  Prediction all;
  all.states = constant_velocity_rollout(s0, horizon, dt_s_);  // [B, A, H, 5]
  all.mask = valid.unsqueeze(-1).expand({s0.size(0), s0.size(1), horizon}).contiguous();
  set_prediction(std::move(all), ps.ego_index);
}

void LogReplayPredictor::prepare(const PredictionScene& ps, int horizon) {
  check_scene(ps, horizon);
  const auto& st = ps.scene.states;  // [B, A, T, 5]
  const long b = st.size(0), a = st.size(1), t = st.size(2);
  const long avail = std::clamp<long>(t - ps.current - 1, 0, horizon);
  Prediction all;
  all.states = torch::zeros({b, a, horizon, 5}, st.options());
  all.mask = torch::zeros({b, a, horizon}, st.options());
  if (avail > 0) {
    all.states.narrow(2, 0, avail).copy_(st.narrow(2, ps.current + 1, avail));
    all.mask.narrow(2, 0, avail).copy_(ps.scene.valid.narrow(2, ps.current + 1, avail));
  }
  all.mask.mul_(ps.scene.valid.select(2, ps.current).unsqueeze(-1));
  set_prediction(std::move(all), ps.ego_index);
}

}  // namespace imapsim::learning
