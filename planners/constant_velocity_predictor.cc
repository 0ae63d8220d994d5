#include "planners/constant_velocity_predictor.h"

#include "env/core/error.h"

namespace imapsim::planners {

void ConstantVelocityPredictor::prepare(const PlanningScene& ps, int horizon) {
  IMAPSIM_CHECK(ps.scene.states.dim() == 4 && ps.scene.states.size(0) == 1,
                "a planning scene holds one scene (B = 1), got states ", ps.scene.states.sizes());
  IMAPSIM_CHECK(horizon >= 1, "horizon ", horizon);
  const auto s0 = ps.scene.states[0].select(1, ps.current);  // [A, 5]
  const auto valid = ps.scene.valid[0].select(1, ps.current);  // [A]
  const auto k = torch::arange(1, horizon + 1, s0.options()).unsqueeze(0);  // [1, H]
  const auto dist = dt_s_ * s0.select(-1, 4).unsqueeze(-1) * k;             // [A, H]
  auto st = s0.unsqueeze(1).expand({s0.size(0), horizon, 5}).clone();
  st.select(-1, 0).add_(dist * s0.select(-1, 2).unsqueeze(-1));
  st.select(-1, 1).add_(dist * s0.select(-1, 3).unsqueeze(-1));
  prediction_.states = st.unsqueeze(0);
  prediction_.mask = valid.unsqueeze(-1).expand({s0.size(0), horizon}).clone().unsqueeze(0);
  prediction_.mask[0][ps.ego_index].zero_();
}

Prediction ConstantVelocityPredictor::predict(const torch::Tensor& ego_states) {
  IMAPSIM_CHECK(prediction_.states.defined(), "ConstantVelocityPredictor::predict before prepare");
  IMAPSIM_CHECK(ego_states.dim() == 3 && ego_states.size(1) == prediction_.states.size(2),
                "ego states must be [M, ", prediction_.states.size(2), ", 5], got ", ego_states.sizes());
  count(1);
  return prediction_;
}

}  // namespace imapsim::planners
