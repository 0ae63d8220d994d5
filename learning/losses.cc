#include "learning/losses.h"

#include "env/road_graph.h"
#include "env/scenario.h"
#include "learning/scene_tensors.h"
#include "learning/segment_distances.h"
#include "learning/torch_unicycle.h"

namespace imapsim::learning {

torch::Tensor huber(const torch::Tensor& x, double delta) {
  auto ax = x.abs();
  return torch::where(ax < delta, 0.5 * x * x, delta * (ax - 0.5 * delta));
}

// Wrapped heading difference from (cos, sin) pairs: never from unwrapped angles.
torch::Tensor heading_error(const torch::Tensor& p, const torch::Tensor& t) {
  auto pc = p.select(-1, kCos), ps = p.select(-1, kSin), tc = t.select(-1, kCos), ts = t.select(-1, kSin);
  auto y = ps * tc - pc * ts, x = pc * tc + ps * ts;
  // Padded samples are all zero: atan2(0, 0) has a NaN gradient that a later mask cannot undo
  // (0 * NaN = NaN), so move them off the origin first.
  auto degenerate = (x.abs() + y.abs()) < 1e-12;
  return torch::atan2(y, torch::where(degenerate, torch::ones_like(x), x));
}

torch::Tensor imitation_loss(const torch::Tensor& pred, const torch::Tensor& target,
                             const torch::Tensor& valid, double delta, double hw) {
  // Invalid targets are zero in the tensors; masking the difference (not the value) keeps them
  // out of the loss and its gradient.
  auto d = pred.narrow(-1, 0, 2) - target.narrow(-1, 0, 2);
  auto per = huber(d, delta).sum(-1) + hw * huber(heading_error(pred, target), delta);
  auto masked = torch::where(valid > 0.5, per, torch::zeros_like(per));
  return masked.sum() / valid.sum().clamp_min(1.0);
}

torch::Tensor weighted_imitation_loss(const torch::Tensor& pred, const torch::Tensor& target,
                                      const torch::Tensor& valid, const torch::Tensor& agent_weight, double delta,
                                      double hw) {
  auto d = pred.narrow(-1, 0, 2) - target.narrow(-1, 0, 2);
  auto per = huber(d, delta).sum(-1) + hw * huber(heading_error(pred, target), delta);
  auto w = torch::where(valid > 0.5, agent_weight.unsqueeze(-1).expand_as(valid), torch::zeros_like(valid));
  auto masked = torch::where(valid > 0.5, per, torch::zeros_like(per));
  return (masked * w).sum() / w.sum().clamp_min(1e-6);
}

torch::Tensor circle_overlap(const torch::Tensor& s, const torch::Tensor& attr) {
  // s [B, A, H, 5] -> centres [B, A, H, 3, 2]
  auto length = attr.select(-1, 0), width = attr.select(-1, 1);
  auto off = (0.5 * length - 0.5 * width).clamp_min(0.0).view({s.size(0), s.size(1), 1, 1});
  auto k = torch::tensor({-1.0f, 0.0f, 1.0f}, s.options()).view({1, 1, 1, 3});
  auto cx = s.select(-1, kX).unsqueeze(-1) + k * off * s.select(-1, kCos).unsqueeze(-1);
  auto cy = s.select(-1, kY).unsqueeze(-1) + k * off * s.select(-1, kSin).unsqueeze(-1);
  auto r = (0.4 * width).view({s.size(0), s.size(1), 1, 1});
  // [B, i, j, H, 3 (i's circle), 3 (j's circle)]
  auto dx = cx.unsqueeze(2).unsqueeze(-1) - cx.unsqueeze(1).unsqueeze(-2);
  auto dy = cy.unsqueeze(2).unsqueeze(-1) - cy.unsqueeze(1).unsqueeze(-2);
  auto d = (dx * dx + dy * dy + 1e-6).sqrt();
  auto rr = r.unsqueeze(2).unsqueeze(-1) + r.unsqueeze(1).unsqueeze(-2);  // [B, i, j, 1, 1, 1]
  return torch::relu(rr - d).pow(2).sum({-1, -2});                      // [B, i, j, H]
}

torch::Tensor collision_pair_mask(const torch::Tensor& attr, const torch::Tensor& present, const torch::Tensor& forced,
                                  const torch::Tensor& start) {
  const long a = attr.size(1);
  auto solid = present * (1.0 - attr.select(-1, 2 + static_cast<int>(AgentType::kPedestrian)));
  auto pair = solid.unsqueeze(2) * solid.unsqueeze(1) * (1.0 - torch::eye(a, attr.options()));
  if (forced.defined()) pair = pair * (1.0 - forced.unsqueeze(2) * forced.unsqueeze(1));
  torch::NoGradGuard no_grad;
  auto at_start = circle_overlap(start.unsqueeze(2), attr).squeeze(-1);  // [B, i, j]
  return pair * (at_start <= 0.0).to(attr.scalar_type());
}

torch::Tensor collision_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                             const torch::Tensor& forced, const torch::Tensor& start) {
  auto pen = circle_overlap(states, attr);                                  // [B, i, j, H]
  auto pair = collision_pair_mask(attr, present, forced, start).unsqueeze(-1);
  // Each unordered pair appears twice (i, j) and (j, i): halve.
  return 0.5 * (pen * pair).sum() / (present.sum() * states.size(2)).clamp_min(1.0);
}

namespace {

// [B, i, j, H]: how far follower i (states [B, A, H, 5]) is inside its desired gap to leader j
// (the same layout), times the lateral gate; 0 when j is not ahead in i's lane. Only positions
// and the follower's speed carry gradients: the gate, "ahead" and the follower's heading are
// constants, so the penalty asks the follower to slow down, not to swerve.
torch::Tensor headway_violation(const torch::Tensor& follower, const torch::Tensor& leader, const torch::Tensor& attr,
                                double time_s, double gap_m) {
  auto fi = follower.unsqueeze(2), lj = leader.unsqueeze(1);  // [B, i, 1, H, 5], [B, 1, j, H, 5]
  auto dx = lj.select(-1, kX) - fi.select(-1, kX), dy = lj.select(-1, kY) - fi.select(-1, kY);
  auto c = fi.select(-1, kCos).detach(), s = fi.select(-1, kSin).detach();
  auto lon = c * dx + s * dy, lat = c * dy - s * dx;  // [B, i, j, H]
  auto length = attr.select(-1, 0), width = attr.select(-1, 1);
  auto half_length = (0.5 * (length.unsqueeze(2) + length.unsqueeze(1))).unsqueeze(-1);  // [B, i, j, 1]
  auto half_width = (0.5 * (width.unsqueeze(2) + width.unsqueeze(1))).unsqueeze(-1);
  torch::Tensor gate;
  {
    torch::NoGradGuard no_grad;
    gate = (1.0 - (lat.abs() - half_width).clamp_min(0.0)).clamp_min(0.0) * (lon > 0.0).to(lon.scalar_type());
  }
  auto desired = gap_m + time_s * fi.select(-1, kSpeed).clamp_min(0.0);
  return torch::relu(desired - (lon - half_length)) * gate;
}

}  // namespace

torch::Tensor headway_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                           const torch::Tensor& forced, const torch::Tensor& start, double time_s, double gap_m) {
  auto pair = collision_pair_mask(attr, present, forced, start);  // [B, i, j]
  {
    torch::NoGradGuard no_grad;
    auto s0 = start.unsqueeze(2);  // [B, A, 1, 5]
    pair = pair * (headway_violation(s0, s0, attr, time_s, gap_m).squeeze(-1) <= 0.0).to(attr.scalar_type());
  }
  auto v = headway_violation(states, states.detach(), attr, time_s, gap_m);  // [B, i, j, H]
  // Huber in metres (delta 1): a cut-in several metres inside the gap costs linearly, not
  // quadratically, so the few large violations cannot outweigh the imitation loss.
  auto cost = torch::where(v < 1.0, 0.5 * v * v, v - 0.5);
  return (cost * pair.unsqueeze(-1)).sum() / (present.sum() * states.size(2)).clamp_min(1.0);
}

namespace {

// Signed distance [B, A, T] of positions xy [B, A, T, 2] to the line of their nearest edge
// segment (a, b [B, S, 2], valid [B, S]) and the mask [B, A, T] of those within 3 m of it.
std::pair<torch::Tensor, torch::Tensor> edge_distance(const torch::Tensor& xy, const torch::Tensor& a,
                                                      const torch::Tensor& b, const torch::Tensor& valid) {
  const long bs = xy.size(0), n = xy.size(1) * xy.size(2);
  const auto q = xy.reshape({bs, n, 2});
  torch::Tensor nearest, near;
  {
    torch::NoGradGuard no_grad;
    const auto segments = torch::cat({a, b}, -1).unsqueeze(1);                // [B, 1, S, 4]
    const auto d2 = point_segment_sq_distances(q.detach(), segments) + (1.0 - valid.unsqueeze(1)) * 1e12;
    auto [best, idx] = d2.min(-1);                                           // [B, n]
    nearest = idx, near = (best < 9.0).to(xy.scalar_type());
  }
  const auto pick = [&](const torch::Tensor& t) { return t.gather(1, nearest.unsqueeze(-1).expand({bs, n, 2})); };
  const auto pa = pick(a), pb = pick(b);                                     // [B, n, 2]
  const auto d = pb - pa;
  const auto len = d.pow(2).sum(-1).clamp_min(1e-9).sqrt();
  const auto cross = (q.select(-1, 0) - pa.select(-1, 0)) * d.select(-1, 1) -
                     (q.select(-1, 1) - pa.select(-1, 1)) * d.select(-1, 0);
  const auto shape = xy.sizes().slice(0, 3);
  return {(cross / len).reshape(shape), near.reshape(shape)};
}

}  // namespace

torch::Tensor offroad_loss(const torch::Tensor& states, const torch::Tensor& attr, const torch::Tensor& present,
                           const torch::Tensor& forced, const torch::Tensor& start, const torch::Tensor& map_points,
                           const torch::Tensor& map_mask, double margin_m) {
  const long bs = states.size(0), l = map_points.size(1), pp = map_points.size(2);
  const auto opts = states.options();
  const int edge = 4 + kNumLightClasses + static_cast<int>(RoadType::kRoadEdge);
  // Edge segments between consecutive road-edge points, the valid ones first (sorted), cut to
  // the largest count in the batch.
  const auto is_edge = (map_points.select(-1, edge) * map_mask).to(opts);   // [B, L, P]
  auto a = map_points.narrow(2, 0, pp - 1).narrow(-1, 0, 2).reshape({bs, l * (pp - 1), 2}).to(opts);
  auto b = map_points.narrow(2, 1, pp - 1).narrow(-1, 0, 2).reshape({bs, l * (pp - 1), 2}).to(opts);
  auto ok = (is_edge.narrow(2, 0, pp - 1) * is_edge.narrow(2, 1, pp - 1)).reshape({bs, l * (pp - 1)});
  const long count = ok.sum(1).max().item<long>();
  if (count == 0) return torch::zeros({}, opts);
  const auto order = std::get<1>(ok.sort(/*stable=*/true, /*dim=*/1, /*descending=*/true)).narrow(1, 0, count);
  const auto idx2 = order.unsqueeze(-1).expand({bs, count, 2});
  a = a.gather(1, idx2), b = b.gather(1, idx2), ok = ok.gather(1, order);

  const auto half_width = 0.5 * attr.select(-1, 1).to(opts);                 // [B, A]
  auto agents = present.to(opts) * (1.0 - attr.select(-1, 2 + static_cast<int>(AgentType::kPedestrian)).to(opts));
  if (forced.defined()) agents = agents * (1.0 - forced.to(opts));
  {
    torch::NoGradGuard no_grad;
    const auto [d0, near0] = edge_distance(start.narrow(-1, 0, 2).unsqueeze(2).to(opts), a, b, ok);
    const auto clear = 1.0 - near0.squeeze(2) * (d0.squeeze(2) + half_width + margin_m > 0.0).to(opts);
    agents = agents * clear;
  }
  const auto [dist, near] = edge_distance(states.narrow(-1, 0, 2), a, b, ok);  // [B, A, H]
  const auto v = torch::relu(dist + half_width.unsqueeze(-1) + margin_m) * near;
  const auto cost = torch::where(v < 1.0, 0.5 * v * v, v - 0.5);
  return (cost * agents.unsqueeze(-1)).sum() / (present.sum() * states.size(2)).clamp_min(1.0);
}

}  // namespace imapsim::learning
