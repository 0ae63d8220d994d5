#include "learning/torch_unicycle.h"

#include "env/core/error.h"

namespace imapsim::learning {

torch::Tensor unicycle_step(const torch::Tensor& s, const torch::Tensor& a, const DynamicsConfig& c) {
  IMAPSIM_CHECK(s.size(-1) == kStateDim && a.size(-1) == kActionDim, "unicycle_step shapes ",
                s.sizes(), " and ", a.sizes());
  const double dt = c.dt_s;
  const auto x = s.select(-1, kX), y = s.select(-1, kY);
  const auto ch = s.select(-1, kCos), sh = s.select(-1, kSin), v = s.select(-1, kSpeed);
  const auto dphi = a.select(-1, 1) * dt;
  const auto cd = torch::cos(dphi), sd = torch::sin(dphi);
  // Same operation order as step_unicycle so that float64 results agree to rounding.
  const auto nx = x + dt * v * ch;
  const auto ny = y + dt * v * sh;
  const auto nc = ch * cd - sh * sd;
  const auto ns = sh * cd + ch * sd;
  const auto nv = torch::relu(v + dt * a.select(-1, 0) - c.min_speed_mps) + c.min_speed_mps;
  return torch::stack({nx, ny, nc, ns, nv}, -1);
}

torch::Tensor to_tensor(const std::vector<AgentState>& states, torch::Dtype dtype) {
  auto out = torch::empty({static_cast<long>(states.size()), kStateDim}, torch::kFloat64);
  auto acc = out.accessor<double, 2>();
  for (std::size_t i = 0; i < states.size(); ++i) {
    const auto& s = states[i];
    acc[i][kX] = s.x_m, acc[i][kY] = s.y_m, acc[i][kCos] = s.cos_heading;
    acc[i][kSin] = s.sin_heading, acc[i][kSpeed] = s.speed_mps;
  }
  return out.to(dtype);
}

std::vector<AgentState> to_states(const torch::Tensor& t) {
  IMAPSIM_CHECK(t.dim() == 2 && t.size(1) == kStateDim, "to_states expects [N, 5], got ", t.sizes());
  const auto d = t.detach().to(torch::kFloat64).contiguous();
  auto acc = d.accessor<double, 2>();
  std::vector<AgentState> out(static_cast<std::size_t>(d.size(0)));
  for (long i = 0; i < d.size(0); ++i)
    out[i] = {acc[i][kX], acc[i][kY], acc[i][kCos], acc[i][kSin], acc[i][kSpeed]};
  return out;
}

torch::Tensor constant_velocity_rollout(const torch::Tensor& s0, int horizon, double dt_s) {
  IMAPSIM_CHECK(s0.dim() >= 1 && s0.size(-1) == kStateDim, "constant_velocity_rollout: states must be [..., 5], got ",
                s0.sizes());
  IMAPSIM_CHECK(horizon >= 1, "constant_velocity_rollout: horizon ", horizon);
  const auto t = torch::arange(1, horizon + 1, s0.options()) * dt_s;  // [H], seconds
  const auto travelled = s0.select(-1, kSpeed).unsqueeze(-1) * t;     // [..., H]
  std::vector<std::int64_t> shape(s0.sizes().begin(), s0.sizes().end());
  shape.insert(shape.end() - 1, horizon);  // [..., H, 5]
  auto out = s0.unsqueeze(-2).expand(shape).clone();
  out.select(-1, kX).add_(travelled * s0.select(-1, kCos).unsqueeze(-1));
  out.select(-1, kY).add_(travelled * s0.select(-1, kSin).unsqueeze(-1));
  return out;
}

}  // namespace imapsim::learning
