#include "planners/log_replay_predictor.h"

#include "env/core/error.h"

namespace imapsim::planners {

void LogReplayPredictor::prepare(const PlanningScene& ps, int horizon) {
  IMAPSIM_CHECK(ps.scene.states.dim() == 4 && ps.scene.states.size(0) == 1,
                "a planning scene holds one scene (B = 1), got states ", ps.scene.states.sizes());
  IMAPSIM_CHECK(horizon >= 1, "horizon ", horizon);
  const auto& st = ps.scene.states[0];  // [A, T, 5]
  const long a = st.size(0), t = st.size(1);
  const long avail = std::clamp<long>(t - ps.current - 1, 0, horizon);
  auto states = torch::zeros({a, horizon, 5}, st.options());
  auto mask = torch::zeros({a, horizon}, st.options());
  if (avail > 0) {
    states.narrow(1, 0, avail).copy_(st.narrow(1, ps.current + 1, avail));
    mask.narrow(1, 0, avail).copy_(ps.scene.valid[0].narrow(1, ps.current + 1, avail));
  }
  // Only agents present now exist (DESIGN section 3), as in the policy's rollout.
  mask.mul_(ps.scene.valid[0].select(1, ps.current).unsqueeze(-1));
  mask[ps.ego_index].zero_();
  prediction_.states = states.unsqueeze(0);
  prediction_.mask = mask.unsqueeze(0);
}

Prediction LogReplayPredictor::predict(const torch::Tensor& ego_states) {
  IMAPSIM_CHECK(prediction_.states.defined(), "LogReplayPredictor::predict before prepare");
  IMAPSIM_CHECK(ego_states.dim() == 3 && ego_states.size(1) == prediction_.states.size(2),
                "ego states must be [M, ", prediction_.states.size(2), ", 5], got ", ego_states.sizes());
  count(1);
  return prediction_;
}

}  // namespace imapsim::planners
