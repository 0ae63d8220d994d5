#include "agents/sampp/sampp_model.h"

#include <cmath>

#include "agents/imap/imap_model.h"
#include "env/core/error.h"

namespace imapsim::sampp {

namespace {
// As the IMAP attention: finite, so an all-masked row stays finite, and exp(-1e9) is exactly 0
// in float, so a masked key gets exactly zero weight.
constexpr double kMaskedLogit = -1e9;
constexpr int kFeatureDim = imap::kAgentFeatureDim;  // 5 state + 6 attributes
constexpr int kPlanStepDim = 6;                       // 5 state + valid flag
}  // namespace

std::string_view to_string(SamppVariant v) { return v == SamppVariant::kPlan ? "sampp_plan" : "sampp"; }

std::optional<SamppVariant> parse_sampp_variant(std::string_view name) {
  if (name == "sampp") return SamppVariant::kPlain;
  if (name == "sampp_plan") return SamppVariant::kPlan;
  return std::nullopt;
}

SamppNetImpl::SamppNetImpl(const SamppConfig& c) : config_(c) {
  IMAPSIM_CHECK(c.hidden > 0 && c.embed > 0 && c.heads > 0 && c.hidden % c.heads == 0,
                "SAMPP sizes: hidden ", c.hidden, " must be a positive multiple of heads ", c.heads);
  IMAPSIM_CHECK(c.history_steps >= 0 && c.horizon > 0, "SAMPP history ", c.history_steps, " / horizon ", c.horizon);
  in_ = register_module("input", torch::nn::Linear(kFeatureDim, c.embed));
  enc_ = register_module("enc", torch::nn::LSTMCell(c.embed, c.hidden));
  if (c.variant == SamppVariant::kPlan) {
    plan1_ = register_module("plan1", torch::nn::Linear(kPlanStepDim * c.horizon, c.hidden));
    plan2_ = register_module("plan2", torch::nn::Linear(c.hidden, c.hidden));
    plan_ctx_ = register_module("plan_ctx", torch::nn::Linear(c.hidden, c.hidden));
  }
  qkv_ = register_module("qkv", torch::nn::Linear(c.hidden, 3 * c.hidden));
  att_out_ = register_module("att_out", torch::nn::Linear(c.hidden, c.hidden));
  ln_ = register_module("ln", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.hidden})));
  dec_ = register_module("dec", torch::nn::LSTMCell(2 * c.hidden, c.hidden));
  out_ = register_module("out", torch::nn::Linear(c.hidden, 2));
}

torch::Tensor SamppNetImpl::features(const torch::Tensor& s, const torch::Tensor& attr) const {
  const auto& c = config_;
  return torch::cat({s.narrow(-1, 0, 2) / c.position_scale_m, s.narrow(-1, 2, 2),
                     s.narrow(-1, 4, 1) / c.speed_scale_mps, attr.narrow(-1, 0, 2) / c.size_scale_m,
                     attr.narrow(-1, 2, attr.size(-1) - 2)},
                    -1);
}

// Hand-written (as IMAP's IntentAttention) to keep the [B, A, ...] layout and exact key masking.
torch::Tensor SamppNetImpl::attention(const torch::Tensor& token, const torch::Tensor& mask) {
  const auto& c = config_;
  const long b = token.size(0), a = token.size(1), heads = c.heads, d = c.hidden / c.heads;
  auto qkv = qkv_(token).view({b, a, 3, heads, d}).permute({2, 0, 3, 1, 4});  // [3, B, H, A, d]
  auto logits = torch::matmul(qkv[0], qkv[1].transpose(-1, -2)) / std::sqrt(static_cast<double>(d));
  logits = logits + ((1.0 - mask) * kMaskedLogit).view({b, 1, 1, a});
  auto w = torch::softmax(logits, -1);
  auto out = torch::matmul(w, qkv[2]).permute({0, 2, 1, 3}).reshape({b, a, c.hidden});
  return ln_(token + att_out_(out));
}

torch::Tensor SamppNetImpl::forward(const torch::Tensor& states, const torch::Tensor& valid,
                                    const torch::Tensor& attr, int current, const torch::Tensor& ego_future,
                                    const torch::Tensor& ego_future_valid) {
  const auto& c = config_;
  IMAPSIM_CHECK(states.dim() == 4 && states.size(3) == 5, "SAMPP states must be [B, A, T, 5]");
  IMAPSIM_CHECK(current >= 0 && current < states.size(2), "SAMPP current step ", current, " outside T = ",
                states.size(2));
  const long b = states.size(0), a = states.size(1), n = b * a;
  auto h = torch::zeros({n, c.hidden}, states.options()), cell = torch::zeros({n, c.hidden}, states.options());
  for (int t = std::max(0, current - c.history_steps); t <= current; ++t) {
    auto x = torch::relu(in_(features(states.select(2, t), attr))).view({n, c.embed});
    auto m = valid.select(2, t).reshape({n, 1});
    auto hc = enc_(x, std::make_tuple(h, cell));
    // An agent invalid at this step keeps its state (its zero-filled sample is not read).
    h = torch::where(m > 0.5, std::get<0>(hc), h);
    cell = torch::where(m > 0.5, std::get<1>(hc), cell);
  }
  auto token = h.view({b, a, c.hidden});
  if (c.variant == SamppVariant::kPlan) {
    IMAPSIM_CHECK(ego_future.defined() && ego_future_valid.defined(), "SAMPP*(plan) needs the ego's future");
    IMAPSIM_CHECK(ego_future.size(1) == c.horizon, "SAMPP*(plan) ego future of ", ego_future.size(1),
                  " steps, expected ", c.horizon);
    auto fv = ego_future_valid.unsqueeze(-1);
    auto f = torch::cat({ego_future.narrow(-1, 0, 2) / c.position_scale_m, ego_future.narrow(-1, 2, 2),
                         ego_future.narrow(-1, 4, 1) / c.speed_scale_mps},
                        -1) * fv;
    auto p = torch::cat({f, fv}, -1).reshape({b, kPlanStepDim * c.horizon});
    p = torch::relu(plan2_(torch::relu(plan1_(p))));
    token = token + plan_ctx_(p).unsqueeze(1);
  }
  auto ctx = attention(token, valid.select(2, current));
  auto inp = torch::cat({token, ctx}, -1).view({n, 2 * c.hidden});
  auto hd = ctx.reshape({n, c.hidden}), cd = torch::zeros_like(hd);
  std::vector<torch::Tensor> steps;
  steps.reserve(static_cast<std::size_t>(c.horizon));
  for (int k = 0; k < c.horizon; ++k) {
    auto hc = dec_(inp, std::make_tuple(hd, cd));
    hd = std::get<0>(hc), cd = std::get<1>(hc);
    steps.push_back(out_(hd));
  }
  auto local = torch::stack(steps, 1).view({b, a, c.horizon, 2}) * c.step_scale_m;  // agent frame
  auto s0 = states.select(2, current);
  auto cs = s0.select(-1, 2).unsqueeze(-1), sn = s0.select(-1, 3).unsqueeze(-1);  // [B, A, 1]
  auto lx = local.select(-1, 0), ly = local.select(-1, 1);
  auto d = torch::stack({cs * lx - sn * ly, sn * lx + cs * ly}, -1);  // window frame
  return s0.narrow(-1, 0, 2).unsqueeze(2) + d.cumsum(2);
}

}  // namespace imapsim::sampp
