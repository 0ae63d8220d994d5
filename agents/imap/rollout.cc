#include "agents/imap/rollout.h"

#include "learning/torch_unicycle.h"
#include "env/core/error.h"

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

RolloutResult rollout(ImapNet& net, const HistoryEncoding& enc, const RolloutOptions& o) {
  IMAPSIM_CHECK(o.horizon >= 1, "horizon ", o.horizon);
  const bool forcing = o.forced_mask.defined();
  torch::Tensor fmask;
  if (forcing) {
    IMAPSIM_CHECK(o.forced_states.defined() && o.forced_states.size(2) >= o.horizon,
                  "forced_states must cover the horizon");
    fmask = o.forced_mask.unsqueeze(-1).to(enc.state0.scalar_type());
  }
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
