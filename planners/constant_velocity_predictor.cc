#include "planners/constant_velocity_predictor.h"

#include "env/core/error.h"
#include "learning/torch_unicycle.h"

namespace imapsim::planners {

void ConstantVelocityPredictor::prepare(const PlanningScene& ps, int horizon) {
  IMAPSIM_CHECK(ps.scene.states.dim() == 4 && ps.scene.states.size(0) == 1,
                "a planning scene holds one scene (B = 1), got states ", ps.scene.states.sizes());
  IMAPSIM_CHECK(horizon >= 1, "horizon ", horizon);
  const auto s0 = ps.scene.states[0].select(1, ps.current);  // [A, 5]
  const auto valid = ps.scene.valid[0].select(1, ps.current);  // [A]
  prediction_.states = learning::constant_velocity_rollout(s0, horizon, dt_s_).unsqueeze(0);  // [1, A, H, 5]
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
