#include "planners/reward.h"

#include "env/core/error.h"
#include "learning/segment_distances.h"
#include "planners/tensor_geometry.h"

namespace imapsim::planners {

RewardTerms evaluate_reward(const RewardWeights& w, const RewardContext& ctx, const JointTrajectories& j) {
  const auto& es = j.ego_states;
  IMAPSIM_CHECK(es.dim() == 3 && es.size(2) == 5, "ego_states must be [M, H, 5], got ", es.sizes());
  const long m = es.size(0), h = es.size(1);
  IMAPSIM_CHECK(j.ego_actions.sizes() == (std::vector<long>{m, h, 2}), "ego_actions must be [", m, ", ", h,
                ", 2], got ", j.ego_actions.sizes());
  const auto& as = j.agent_states;
  IMAPSIM_CHECK(as.dim() == 4 && (as.size(0) == 1 || as.size(0) == m) && as.size(2) == h && as.size(3) == 5,
                "agent_states must be [", m, " or 1, A, ", h, ", 5], got ", as.sizes());
  const long a = as.size(1);
  IMAPSIM_CHECK(j.agent_mask.sizes() == (std::vector<long>{as.size(0), a, h}), "agent_mask must be [",
                as.size(0), ", ", a, ", ", h, "], got ", j.agent_mask.sizes());
  IMAPSIM_CHECK(j.agent_sizes.sizes() == (std::vector<long>{a, 2}), "agent_sizes must be [", a,
                ", 2], got ", j.agent_sizes.sizes());
  IMAPSIM_CHECK(j.ego_size.numel() == 2, "ego_size must hold length and width");
  IMAPSIM_CHECK(ctx.adversarial_target < a, "adversarial target ", ctx.adversarial_target, " of ", a, " agents");

  const auto opts = es.options();
  const auto zero = torch::zeros({m}, opts);
  const auto mask = j.agent_mask.to(opts);
  const auto ego_p = es.narrow(-1, 0, 2);                    // [M, H, 2]
  const auto oth_p = as.narrow(-1, 0, 2).to(opts);           // [M|1, A, H, 2]
  RewardTerms r;

  // Proximity: 1/d summed over present others and steps.
  if (w.proximity != 0.0) {
    const auto d = (oth_p - ego_p.unsqueeze(1)).pow(2).sum(-1).sqrt().clamp_min(w.min_distance_m);  // [M, A, H]
    r.proximity = -w.proximity * (mask / d).sum({1, 2});
  } else {
    r.proximity = zero;
  }

  if (w.heading != 0.0 && ctx.target_heading_rad) {
    const auto phi = heading_of(es.select(1, h - 1));
    r.heading = -w.heading * wrap_angle(phi - *ctx.target_heading_rad).abs();
  } else {
    r.heading = zero;
  }

  const auto act = j.ego_actions.to(opts);
  r.action = -(w.accel * act.select(-1, 0).pow(2) + w.yaw_rate * act.select(-1, 1).pow(2)).sum(1);

  if (w.lane != 0.0 && ctx.reference.defined()) {
    r.lane = -w.lane * learning::point_polyline_distance(ego_p, ctx.reference.to(opts)).sum(1);
  } else {
    r.lane = zero;
  }

  const auto ego_size = j.ego_size.to(opts).reshape({2});
  const auto ego_c = cover_centres(es, ego_size);   // [M, H, n, 2]
  const auto ego_r = cover_radius(ego_size);        // []
  if (w.collision != 0.0) {
    const auto sizes = j.agent_sizes.to(opts).unsqueeze(1);                  // [A, 1, 2]
    const auto oth_c = cover_centres(as.to(opts), sizes);                    // [M|1, A, H, n, 2]
    const auto depth = cover_overlap(ego_c.unsqueeze(1), ego_r, oth_c, cover_radius(sizes));  // [M, A, H]
    r.collision = -w.collision * (depth * mask).sum({1, 2});
  } else {
    r.collision = zero;
  }

  const bool field = !ctx.road_edge_field.empty();
  if (w.offroad != 0.0 && (field || (ctx.road_edges.defined() && ctx.road_edges.size(0) > 0))) {
    if (field)
      IMAPSIM_CHECK(ctx.road_edge_field.config().cap_m >= ego_r.item<double>(), "edge field cap ",
                    ctx.road_edge_field.config().cap_m, " m below the ego's cover radius ", ego_r.item<double>(), " m");
    const auto d = field ? ctx.road_edge_field.distance(ego_c)                            // [M, H, n]
                         : learning::point_segments_min_distance(ego_c, ctx.road_edges.to(opts));
    const auto depth = torch::relu(ego_r - std::get<0>(d.min(-1)));  // [M, H]
    r.offroad = -w.offroad * depth.sum(1);
  } else {
    r.offroad = zero;
  }

  if (w.speed != 0.0) {
    r.speed = -w.speed * (es.select(-1, 4) - w.target_speed_mps).pow(2).sum(1);
  } else {
    r.speed = zero;
  }

  if (w.adversarial_speed != 0.0 && ctx.adversarial_target >= 0) {
    const auto t = ctx.adversarial_target;
    const auto v = as.select(1, t).select(-1, 4).to(opts) * mask.select(1, t);  // [M|1, H]
    r.adversarial = (-w.adversarial_speed * v.sum(1)).expand({m}).clone();
  } else {
    r.adversarial = zero;
  }

  r.total = r.proximity + r.heading + r.action + r.lane + r.collision + r.offroad + r.speed + r.adversarial;
  return r;
}

}  // namespace imapsim::planners
