#include "learning/nlls.h"

#include <torch/torch.h>

#include "learning/torch_unicycle.h"
#include "env/core/error.h"

namespace imapsim::learning {

std::vector<AgentState> nlls_rejoin(const AgentState& start, std::span<const AgentState> target,
                                    const DynamicsConfig& dyn, const NllsConfig& cfg) {
  IMAPSIM_CHECK(!target.empty(), "nlls_rejoin needs a target");
  const long n = static_cast<long>(target.size());
  torch::NoGradGuard outer_guard;  // re-enabled below only for the fit
  auto s0 = to_tensor({start}).squeeze(0);
  auto tgt = to_tensor(std::vector<AgentState>(target.begin(), target.end()));  // [N, 5]
  auto bounds = torch::tensor({dyn.max_accel_mps2, dyn.max_yaw_rate_radps}, torch::kFloat64);
  auto w = torch::arange(1, n + 1, torch::kFloat64) / static_cast<double>(n);
  w = torch::clamp(2.0 * w, 0.0, 1.0).pow(2);
  torch::Tensor u;
  {
    torch::AutoGradMode grad(true);
    u = torch::zeros({n, 2}, torch::kFloat64).requires_grad_(true);
    torch::optim::LBFGS opt({u}, torch::optim::LBFGSOptions(1.0).max_iter(cfg.iterations).line_search_fn("strong_wolfe"));
    auto simulate = [&] {
      auto a = torch::tanh(u) * bounds;
      std::vector<torch::Tensor> out;
      auto s = s0;
      for (long k = 0; k < n; ++k) out.push_back(s = unicycle_step(s, a[k], dyn));
      return torch::stack(out);
    };
    auto closure = [&] {
      opt.zero_grad();
      auto s = simulate();
      auto dpos = (s.narrow(1, 0, 2) - tgt.narrow(1, 0, 2)).pow(2).sum(1);
      auto dhead = torch::atan2(s.select(1, kSin) * tgt.select(1, kCos) - s.select(1, kCos) * tgt.select(1, kSin),
                                s.select(1, kCos) * tgt.select(1, kCos) + s.select(1, kSin) * tgt.select(1, kSin));
      auto loss = (w * (dpos + cfg.heading_weight * dhead.pow(2))).sum() + cfg.action_weight * u.pow(2).sum();
      loss.backward();
      return loss;
    };
    opt.step(closure);
  }
  auto a = torch::tanh(u.detach()) * bounds;
  std::vector<AgentState> out;
  out.reserve(target.size());
  auto s = s0;
  for (long k = 0; k < n; ++k) {
    s = unicycle_step(s, a[k], dyn);
    out.push_back(to_states(s.unsqueeze(0))[0]);
  }
  return out;
}

}  // namespace imapsim::learning
