#include "agents/imap/rollout.h"

#include "agents/imap/fast_step.h"
#include "learning/torch_unicycle.h"
#include "env/core/error.h"

#include <algorithm>
#include <optional>

namespace imapsim::imap {

HistoryEncoding encode_history(ImapNet& net, const learning::SceneTensors& scene, int current, int history_steps) {
  IMAPSIM_CHECK(scene.states.dim() == 4 && scene.states.size(-1) == learning::kStateDim, "scene states shape ",
                scene.states.sizes());
  IMAPSIM_CHECK(current >= history_steps && current < scene.states.size(2), "current step ", current,
                " with ", history_steps, " history steps outside T = ", scene.states.size(2));
  HistoryEncoding enc;
  const long b = scene.states.size(0), a = scene.states.size(1);
  enc.attr = scene.attr;
  enc.map = net->encode_map(scene.map_points, scene.map_mask);
  auto h = net->zero_hidden(b, a).to(scene.states.scalar_type());
  // Only agents present at the current step exist (DESIGN section 3); earlier steps only add
  // history for them.
  enc.mask = scene.valid.select(2, current);
  // With autograd off the steps below are the fast step's, and nothing writes the weights.
  std::optional<FastImapStep::TransposedWeights> transposed;
  if (!torch::GradMode::is_enabled()) transposed.emplace(*net);
  for (int t = current - history_steps; t <= current; ++t) {
    auto m = scene.valid.select(2, t) * enc.mask;
    auto out = net->step(scene.states.select(2, t), scene.attr, m, h, enc.map);
    h = out.hidden;
    if (t == current) enc.mu = out.mu;
  }
  enc.hidden = h;
  enc.state0 = scene.states.select(2, current) * enc.mask.unsqueeze(-1);
  return enc;
}

HistoryEncoding repeat_encoding(const HistoryEncoding& e, long n) {
  auto rep = [n](const torch::Tensor& t) {
    return t.defined() ? t.repeat_interleave(n, 0) : t;
  };
  HistoryEncoding r;
  r.hidden = rep(e.hidden), r.mu = rep(e.mu), r.state0 = rep(e.state0), r.mask = rep(e.mask);
  r.attr = rep(e.attr);
  r.map.embedding = rep(e.map.embedding), r.map.mask = rep(e.map.mask);
  r.map.key = rep(e.map.key), r.map.value = rep(e.map.value);
  r.map.points = rep(e.map.points), r.map.dirs = rep(e.map.dirs), r.map.point_mask = rep(e.map.point_mask);
  r.map.points_xy = rep(e.map.points_xy);
  return r;
}

namespace {

// Whether the rollout can write its states and actions in place: autograd off (the planners and
// the predictor at inference) and CPU float32 tensors. The unicycle and the forcing then run as
// one loop over the agents per step, where the op path spends about a dozen LibTorch ops (and
// their allocations) per step: at IBR-MPC's one-scene batches more than the arithmetic.
bool rolls_in_place(const HistoryEncoding& enc, const RolloutOptions& o) {
  if (torch::GradMode::is_enabled()) return false;
  const auto plain = [](const torch::Tensor& t) {
    return !t.defined() || (t.device().is_cpu() && t.scalar_type() == torch::kFloat32);
  };
  return enc.state0.dim() == 3 && plain(enc.state0) && plain(o.forced_mask) && plain(o.forced_states);
}

// The op path's arithmetic, row by row: the unicycle step, then where forced
// f F + (1 - f) s, in that order of operations.
RolloutResult rollout_in_place(ImapNet& net, const HistoryEncoding& enc, const RolloutOptions& o) {
  const FastImapStep::TransposedWeights transposed(*net);  // nothing writes the weights in here
  const long rows = enc.state0.size(0) * enc.state0.size(1), h = o.horizon;
  const auto& dyn = net->config().dynamics;
  const auto opts = enc.state0.options();
  auto states = torch::empty({enc.state0.size(0), enc.state0.size(1), h, 5}, opts);
  auto actions = torch::empty({enc.state0.size(0), enc.state0.size(1), h, 2}, opts);
  auto current = enc.state0.contiguous().clone();  // [B, A, 5]: the policy's input each step
  const bool forcing = o.forced_mask.defined();
  torch::Tensor fmask, fstates;
  if (forcing) fmask = o.forced_mask.contiguous(), fstates = o.forced_states.contiguous();
  const long forced_steps = forcing ? fstates.size(2) : 0;
  const float* forced_mask = forcing ? fmask.data_ptr<float>() : nullptr;
  const float* forced_states = forcing ? fstates.data_ptr<float>() : nullptr;
  float* out_s = states.data_ptr<float>();
  float* out_a = actions.data_ptr<float>();
  float* cur = current.data_ptr<float>();
  auto hidden = enc.hidden;
  auto a = net->action(enc.mu, o.mode, o.generator).contiguous();
  for (long k = 0; k < h; ++k) {
    const float* act = a.data_ptr<float>();
    for (long r = 0; r < rows; ++r) {
      float* s_next = out_s + (r * h + k) * 5;
      float* a_now = out_a + (r * h + k) * 2;
      a_now[0] = act[2 * r], a_now[1] = act[2 * r + 1];
      learning::unicycle_step_row(cur + r * 5, a_now, s_next, dyn);
      if (forcing) {
        const float f = forced_mask[r];
        const float* forced = forced_states + (r * forced_steps + k) * 5;
        for (int c = 0; c < 5; ++c) s_next[c] = f * forced[c] + (1.0f - f) * s_next[c];
      }
      std::copy(s_next, s_next + 5, cur + r * 5);
    }
    if (k + 1 == h) break;
    auto out = net->step(current, enc.attr, enc.mask, hidden, enc.map);
    hidden = out.hidden;
    a = net->action(out.mu, o.mode, o.generator).contiguous();
  }
  return {states, actions};
}

}  // namespace

RolloutResult rollout(ImapNet& net, const HistoryEncoding& enc, const RolloutOptions& o) {
  IMAPSIM_CHECK(o.horizon >= 1, "horizon ", o.horizon);
  const bool forcing = o.forced_mask.defined();
  torch::Tensor fmask;
  if (forcing) {
    IMAPSIM_CHECK(o.forced_states.defined() && o.forced_states.size(2) >= o.horizon,
                  "forced_states must cover the horizon");
    IMAPSIM_CHECK(o.forced_mask.sizes() == enc.state0.sizes().slice(0, 2) &&
                      o.forced_states.sizes().slice(0, 2) == enc.state0.sizes().slice(0, 2),
                  "forced_mask ", o.forced_mask.sizes(), " and forced_states ", o.forced_states.sizes(),
                  " must match the encoding's [B, A] = ", enc.state0.sizes().slice(0, 2));
  }
  if (rolls_in_place(enc, o)) return rollout_in_place(net, enc, o);
  if (forcing) fmask = o.forced_mask.unsqueeze(-1).to(enc.state0.scalar_type());
  const auto& dyn = net->config().dynamics;
  auto s = enc.state0;
  auto h = enc.hidden;
  auto a = net->action(enc.mu, o.mode, o.generator);
  std::vector<torch::Tensor> states, actions;
  states.reserve(o.horizon), actions.reserve(o.horizon);
  for (int k = 1; k <= o.horizon; ++k) {
    actions.push_back(a);
    s = learning::unicycle_step(s, a, dyn);
    if (forcing) s = fmask * o.forced_states.select(2, k - 1) + (1.0 - fmask) * s;
    states.push_back(s);
    if (k == o.horizon) break;
    auto out = net->step(s, enc.attr, enc.mask, h, enc.map);
    h = out.hidden;
    a = net->action(out.mu, o.mode, o.generator);
  }
  return {torch::stack(states, 2), torch::stack(actions, 2)};
}

}  // namespace imapsim::imap
