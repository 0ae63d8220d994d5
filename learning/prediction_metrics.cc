#include "learning/prediction_metrics.h"

#include "env/scenario.h"
#include "learning/torch_unicycle.h"

namespace imapsim::learning {

void PredictionMetrics::add(const SceneTensors& batch, const torch::Tensor& pred_xy, const torch::Tensor& v,
                            double loss) {
  torch::NoGradGuard no_grad;
  const auto& w = w_;
  auto target = batch.states.narrow(2, w.history_steps + 1, w.horizon);
  const double n = v.sum().item<double>();
  loss_sum_ += loss * n, loss_n_ += n;
  auto dist = (pred_xy - target.narrow(-1, 0, 2)).norm(2, -1);  // [B, A, H]
  // Constant speed and heading from t0 (the unicycle with zero action).
  auto s0 = batch.states.select(2, w.history_steps);
  auto cv = constant_velocity_rollout(s0, w.horizon, dt_s_);  // [B, A, H, 5]
  auto cvd = (cv.narrow(-1, kX, 2) - target.narrow(-1, kX, 2)).norm(2, -1);
  auto nvalid = v.sum(-1);
  auto ade_agent = (dist * v).sum(-1) / nvalid.clamp_min(1.0);
  auto sel = v.select(-1, w.horizon - 1) > 0.5;  // valid at the last step
  auto full = nvalid > w.horizon - 0.5;
  auto vehicle = batch.attr.select(-1, 2 + static_cast<int>(AgentType::kVehicle)) > 0.5;
  auto moving = full.logical_and(vehicle).logical_and(s0.select(-1, kSpeed) > 1.0)
                    .logical_and(batch.valid.select(2, w.history_steps) > 0.5);
  st_.agents += sel.sum().item<long>();
  ade_ += ade_agent.masked_select(sel).sum().item<double>();
  fde_ += dist.select(-1, w.horizon - 1).masked_select(sel).sum().item<double>();
  st_.moving += moving.sum().item<long>();
  adem_ += ade_agent.masked_select(moving).sum().item<double>();
  fdem_ += dist.select(-1, w.horizon - 1).masked_select(moving).sum().item<double>();
  cvade_ += cvd.mean(-1).masked_select(moving).sum().item<double>();
  cvfde_ += cvd.select(-1, w.horizon - 1).masked_select(moving).sum().item<double>();
}

EvalStats PredictionMetrics::result() const {
  EvalStats st = st_;
  st.loss = loss_n_ > 0 ? loss_sum_ / loss_n_ : 0.0;
  if (st.agents > 0) st.ade_m = ade_ / st.agents, st.fde_m = fde_ / st.agents;
  if (st.moving > 0) {
    st.ade_moving_m = adem_ / st.moving, st.fde_moving_m = fdem_ / st.moving;
    st.cv_ade_moving_m = cvade_ / st.moving, st.cv_fde_moving_m = cvfde_ / st.moving;
  }
  return st;
}

}  // namespace imapsim::learning
