#include "learning/torch_unicycle.h"

#include "env/core/error.h"

#include <vector>

namespace imapsim::learning {

namespace {

// Whether a step can run as one plain loop instead of about 25 LibTorch ops: nothing for autograd
// to record, float32 CPU tensors, states and actions with the same leading shape. At inference
// (the planners' ego rollouts, the policy's rollouts at a few agents) the ops' dispatch and
// allocations, not the arithmetic, are the step's cost. float64 keeps the op path: its one
// inference caller builds training data (the NLLS augmentation, learning/nlls.cc), whose bits
// the recorded trainings reproduce.
bool runs_as_loop(const torch::Tensor& s, const torch::Tensor& a) {
  if (torch::GradMode::is_enabled() && (s.requires_grad() || a.requires_grad())) return false;
  if (!s.device().is_cpu() || !a.device().is_cpu() || s.scalar_type() != a.scalar_type()) return false;
  if (s.scalar_type() != torch::kFloat32) return false;
  if (s.dim() != a.dim()) return false;
  for (long d = 0; d + 1 < s.dim(); ++d)
    if (s.size(d) != a.size(d)) return false;
  return true;
}

// s0 [..., 5] and actions [..., H, 2] (float32, the same leading dimensions) -> [..., H, 5].
torch::Tensor loop_rollout(const torch::Tensor& s0, const torch::Tensor& actions, const DynamicsConfig& c) {
  const auto s = s0.contiguous(), a = actions.contiguous();
  const long n = s.numel() / kStateDim, h = a.size(-2);
  std::vector<std::int64_t> shape(s.sizes().begin(), s.sizes().end());
  shape.insert(shape.end() - 1, h);
  auto out = torch::empty(shape, s.options());
  const float* states0 = s.data_ptr<float>();
  const float* act = a.data_ptr<float>();
  float* next = out.data_ptr<float>();
  for (long i = 0; i < n; ++i) {
    const float* prev = states0 + i * kStateDim;
    for (long k = 0; k < h; ++k, next += kStateDim) {
      unicycle_step_row(prev, act + (i * h + k) * kActionDim, next, c);
      prev = next;
    }
  }
  return out;
}

}  // namespace

torch::Tensor unicycle_step(const torch::Tensor& s, const torch::Tensor& a, const DynamicsConfig& c) {
  IMAPSIM_CHECK(s.size(-1) == kStateDim && a.size(-1) == kActionDim, "unicycle_step shapes ",
                s.sizes(), " and ", a.sizes());
  if (runs_as_loop(s, a)) return loop_rollout(s, a.unsqueeze(-2), c).squeeze(-2);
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

torch::Tensor unicycle_rollout(const torch::Tensor& s0, const torch::Tensor& actions, const DynamicsConfig& c) {
  IMAPSIM_CHECK(s0.dim() >= 1 && s0.size(-1) == kStateDim && actions.dim() == s0.dim() + 1 &&
                    actions.size(-1) == kActionDim,
                "unicycle_rollout: states [..., 5] and actions [..., H, 2], got ", s0.sizes(), " and ",
                actions.sizes());
  for (long d = 0; d + 1 < s0.dim(); ++d)
    IMAPSIM_CHECK(s0.size(d) == actions.size(d), "unicycle_rollout: states ", s0.sizes(), " and actions ",
                  actions.sizes(), " differ in their leading dimensions");
  const long h = actions.size(-2);
  IMAPSIM_CHECK(h >= 1, "unicycle_rollout: no steps in actions ", actions.sizes());
  if (runs_as_loop(s0, actions.select(-2, 0))) return loop_rollout(s0, actions, c);
  std::vector<torch::Tensor> out;
  out.reserve(static_cast<std::size_t>(h));
  auto s = s0;
  for (long k = 0; k < h; ++k) out.push_back(s = unicycle_step(s, actions.select(-2, k), c));
  return torch::stack(out, -2);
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
