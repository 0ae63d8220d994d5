#include "learning/dataset.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include "learning/scene_tensors.h"
#include "learning/nlls.h"
#include "learning/torch_unicycle.h"
#include "env/core/error.h"

namespace imapsim::learning {

WindowDataset::WindowDataset(std::vector<Scenario> scenes, const WindowConfig& cfg, int t0_min,
                             int t0_max, int t0_stride)
    : config_(cfg) {
  IMAPSIM_CHECK(cfg.max_agents >= 1 && cfg.max_polylines >= 1 && cfg.points_per_segment >= 2,
                "window sizes");
  IMAPSIM_CHECK(t0_min >= cfg.history_steps && t0_stride >= 1, "t0_min ", t0_min, " t0_stride ", t0_stride);
  const int p = cfg.points_per_segment;
  for (auto& sc : scenes) {
    if (!sc.has_future() || sc.num_steps < t0_min + cfg.horizon + 1) continue;
    if (sc.ego_index < 0) choose_ego(sc);
    SceneData data;
    data.segments = split_map(sc.road_graph, p);
    const int scene_index = static_cast<int>(scenes_.size());
    const int t0_last = std::min(t0_max, sc.num_steps - 1 - cfg.horizon);
    for (int t0 = t0_min; t0 <= t0_last; t0 += t0_stride)
      if (sc.ego().valid_at(t0)) windows_.push_back({scene_index, t0});
    data.scenario = std::move(sc);
    scenes_.push_back(std::move(data));
  }
}

namespace {

// The centre first, then the nearest others valid at t0 within the radius.
std::vector<int> select_agents(const Scenario& sc, int centre, int t0, const WindowConfig& c) {
  const int n = static_cast<int>(sc.tracks.size());
  std::vector<Vec2> positions(n);
  std::vector<std::uint8_t> present(n, 0);
  for (int i = 0; i < n; ++i)
    if (sc.tracks[i].valid_at(t0)) positions[i] = sc.tracks[i].position_m[t0], present[i] = 1;
  std::vector<int> agents{centre};
  for (int i : nearest_others(positions, present, centre, c.agent_radius_m)) {
    if (static_cast<int>(agents.size()) >= c.max_agents) break;
    agents.push_back(i);
  }
  return agents;
}

// Position, heading and arc length along a logged path (window frame), at arc length `at`.
struct PathPoint {
  float x, y, c, s;
};
PathPoint point_along(const std::vector<float>& xs, const std::vector<float>& ys, const std::vector<double>& arc,
                      double at) {
  std::size_t k = 1;
  while (k + 1 < arc.size() && arc[k] < at) ++k;
  const double len = arc[k] - arc[k - 1];
  const double u = len > 1e-9 ? std::clamp((at - arc[k - 1]) / len, 0.0, 1.0) : 0.0;
  const double dx = xs[k] - xs[k - 1], dy = ys[k] - ys[k - 1], n = std::hypot(dx, dy);
  PathPoint p;
  p.x = static_cast<float>(xs[k - 1] + u * dx), p.y = static_cast<float>(ys[k - 1] + u * dy);
  p.c = n > 1e-9 ? static_cast<float>(dx / n) : 1.0f, p.s = n > 1e-9 ? static_cast<float>(dy / n) : 0.0f;
  return p;
}

// Does the car with t0 state `l` lead the one with state `f`: ahead of it by up to 40 m in its
// frame, less than 2 m aside, heading within 0.5 rad? `ahead_m` gets the distance ahead.
bool leads(const float* f, const float* l, double* ahead_m) {
  const double dx = l[kX] - f[kX], dy = l[kY] - f[kY];
  const double ahead = dx * f[kCos] + dy * f[kSin], aside = -dx * f[kSin] + dy * f[kCos];
  const double cos_diff = f[kCos] * l[kCos] + f[kSin] * l[kSin];
  *ahead_m = ahead;
  return ahead > 0.0 && ahead < 40.0 && std::abs(aside) < 2.0 && cos_diff > std::cos(0.5);
}

// An agent's logged future t0 .. end (window frame) as a path: positions, logged headings, arc.
struct FuturePath {
  std::vector<double> x, y, c, s, arc;
  // Arc length of (px, py)'s projection (past the last point, along the last segment) and the
  // signed lateral offset there.
  std::pair<double, double> project(double px, double py) const {
    double best_d2 = std::numeric_limits<double>::infinity(), at = 0.0, lateral = 0.0;
    for (std::size_t k = 1; k < x.size(); ++k) {
      const double ux = x[k] - x[k - 1], uy = y[k] - y[k - 1], len = std::hypot(ux, uy);
      if (len < 1e-6) continue;
      const double along = ((px - x[k - 1]) * ux + (py - y[k - 1]) * uy) / len;
      const double u = k + 1 == x.size() ? std::max(along, 0.0) : std::clamp(along, 0.0, len);
      const double qx = x[k - 1] + u * ux / len, qy = y[k - 1] + u * uy / len;
      const double d2 = (px - qx) * (px - qx) + (py - qy) * (py - qy);
      if (d2 < best_d2)
        best_d2 = d2, at = arc[k - 1] + u, lateral = (-(px - x[k - 1]) * uy + (py - y[k - 1]) * ux) / len;
    }
    return {at, lateral};
  }
  // Pose at arc length `at` (clamped to the path): the position interpolated, the heading the
  // logged one interpolated (a stopped car keeps its heading; a zero-length step has none).
  void put(double at, float* q) const {
    std::size_t k = 1;
    while (k + 1 < arc.size() && arc[k] < at) ++k;
    const double len = arc[k] - arc[k - 1];
    const double u = len > 1e-9 ? std::clamp((at - arc[k - 1]) / len, 0.0, 1.0) : 0.0;
    const double hc = c[k - 1] + u * (c[k] - c[k - 1]), hs = s[k - 1] + u * (s[k] - s[k - 1]);
    const double n = std::max(std::hypot(hc, hs), 1e-9);
    q[kX] = static_cast<float>(x[k - 1] + u * (x[k] - x[k - 1]));
    q[kY] = static_cast<float>(y[k - 1] + u * (y[k] - y[k - 1]));
    q[kCos] = static_cast<float>(hc / n), q[kSin] = static_cast<float>(hs / n);
  }
};

// Rewrites `follower`'s future (states t0 + 1 ..) as its logged path driven behind `leader`'s
// (already rewritten) future: at the lower of the logged speed and the IDM speed, or, with
// aug.follower_reacts_to_change, at the logged speed less the reaction to how the rewritten
// leader differs from `logged_leader` (its states before the rewrite; read only then). Lengths in m.
void drive_behind(float* follower, const float* leader, const float* logged_leader, double follower_length_m,
                  double leader_length_m, int h, int steps, const AugmentConfig& aug) {
  auto at = [&](auto* states, int k) { return states + k * kStateDim; };
  FuturePath path;
  for (int k = h; k < steps; ++k) {
    const float* q = at(follower, k);
    if (k > h) path.arc.push_back(path.arc.back() + std::hypot(q[kX] - path.x.back(), q[kY] - path.y.back()));
    else path.arc.push_back(0.0);
    path.x.push_back(q[kX]), path.y.push_back(q[kY]), path.c.push_back(q[kCos]), path.s.push_back(q[kSin]);
  }
  const double dt = DynamicsConfig{}.dt_s, half_lengths = 0.5 * (follower_length_m + leader_length_m);
  const double sqrt_ab = std::sqrt(aug.follower_accel_mps2 * aug.follower_decel_mps2);
  double travelled = 0.0, v = at(follower, h)[kSpeed], deficit = 0.0;
  // Where the gap has gone, IDM's formula is undefined: ask for more braking than any bound allows,
  // so the follower brakes at the cap that clips it below (and, for the reaction target, the
  // deficit covers the rest of the logged speed).
  constexpr double kGapGoneAccelMps2 = -1e3;
  // IDM's acceleration behind the car with state l (before the dynamics' bound).
  auto idm_accel = [&](const float* l) {
    const auto [leader_at, lateral] = path.project(l[kX], l[kY]);
    if (std::abs(lateral) >= 2.5) return aug.follower_accel_mps2;  // no car ahead in the path: back towards the log
    const double gap = leader_at - travelled - half_lengths;
    const double desired = aug.follower_min_gap_m +
                           std::max(0.0, v * aug.follower_time_headway_s + v * (v - l[kSpeed]) / (2.0 * sqrt_ab));
    return gap > 0.1 ? aug.follower_accel_mps2 * (1.0 - (desired / gap) * (desired / gap)) : kGapGoneAccelMps2;
  };
  for (int k = h + 1; k < steps; ++k) {
    const int i = k - h;
    const double logged_v = (path.arc[i] - path.arc[i - 1]) / dt;
    double next_v = 0.0;
    if (aug.follower_reacts_to_change) {
      deficit += dt * std::max(0.0, idm_accel(at(logged_leader, k - 1)) - idm_accel(at(leader, k - 1)));
      next_v = std::max(0.0, std::min(logged_v, std::max(logged_v - deficit, v - dt * aug.follower_max_decel_mps2)));
      deficit = logged_v - next_v;
    } else {
      const double accel = std::max(idm_accel(at(leader, k - 1)), -aug.follower_max_decel_mps2);
      next_v = std::clamp(v + dt * accel, 0.0, logged_v);
    }
    travelled = std::min(travelled + 0.5 * (v + next_v) * dt, path.arc.back());
    v = next_v;
    float* q = at(follower, k);
    path.put(travelled, q);
    q[kSpeed] = static_cast<float>(v);
  }
}

// A synthetic follower (AugmentConfig::synthetic_follower_probability): a copy of `lead`'s logged
// motion over the whole window, shifted back along its path by one car length plus a time
// headway U[synthetic_headway_min_s, _max_s] x its t0 speed (straight back along its first
// heading before the path's first sample). It takes the first free agent slot, or the farthest
// agent's when the window is full. None when the leader is not valid over the whole window or
// the copy would come within 4 m of another agent during the history (a car already there).
std::optional<std::size_t> place_synthetic_follower(std::size_t lead, std::size_t agents, int max_agents, int steps,
                                                    int h, std::mt19937_64* rng, const AugmentConfig& aug,
                                                    float* attr, float* states, float* valid) {
  auto state = [&](std::size_t ai, int k) { return states + (ai * steps + k) * kStateDim; };
  const std::size_t slot = agents < static_cast<std::size_t>(max_agents) ? agents : max_agents - 1;
  if (slot == 0 || slot == lead) return std::nullopt;
  for (int k = 0; k < steps; ++k)
    if (valid[lead * steps + k] < 0.5f) return std::nullopt;
  std::vector<float> xs, ys;
  std::vector<double> arc;
  for (int k = 0; k < steps; ++k) {
    xs.push_back(state(lead, k)[kX]), ys.push_back(state(lead, k)[kY]);
    arc.push_back(k == 0 ? 0.0 : arc.back() + std::hypot(xs[k] - xs[k - 1], ys[k] - ys[k - 1]));
  }
  const double length_m = attr[lead * kAgentAttrDim];
  const double headway_s = std::uniform_real_distribution<double>(aug.synthetic_headway_min_s, aug.synthetic_headway_max_s)(*rng);
  const double behind_m = length_m + headway_s * state(lead, h)[kSpeed];
  const float c0 = state(lead, 0)[kCos], s0 = state(lead, 0)[kSin];
  std::vector<float> copy(static_cast<std::size_t>(steps) * kStateDim);
  for (int k = 0; k < steps; ++k) {
    float* q = copy.data() + k * kStateDim;
    const double at = arc[k] - behind_m;
    if (at >= 0.0) {
      const PathPoint p = point_along(xs, ys, arc, at);
      q[kX] = p.x, q[kY] = p.y, q[kCos] = p.c, q[kSin] = p.s;
    } else {
      q[kX] = static_cast<float>(xs[0] + at * c0), q[kY] = static_cast<float>(ys[0] + at * s0), q[kCos] = c0, q[kSin] = s0;
    }
    q[kSpeed] = state(lead, k)[kSpeed];
  }
  for (std::size_t j = 0; j < agents; ++j) {  // select_agents keeps agents <= max_agents
    if (j == lead || j == slot) continue;
    for (int k = 0; k <= h; ++k) {
      if (valid[j * steps + k] < 0.5f) continue;
      const float* q = copy.data() + k * kStateDim;
      if (std::hypot(q[kX] - state(j, k)[kX], q[kY] - state(j, k)[kY]) < 4.0) return std::nullopt;
    }
  }
  std::copy(copy.begin(), copy.end(), state(slot, 0));
  std::fill(valid + slot * steps, valid + (slot + 1) * steps, 1.0f);
  std::copy(attr + lead * kAgentAttrDim, attr + (lead + 1) * kAgentAttrDim, attr + slot * kAgentAttrDim);
  return slot;
}

}  // namespace

void WindowDataset::force_agents(std::span<const int> agents, std::mt19937_64* rng, const AugmentConfig& aug,
                                 float* attr, float* states, float* valid, float* forced, float* reacting) const {
  const auto& c = config_;
  const int steps = c.steps(), h = c.history_steps;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto full_future = [&](std::size_t ai) {
    for (int k = h; k < steps; ++k)
      if (valid[ai * steps + k] < 0.5f) return false;
    return true;
  };
  auto state = [&](std::size_t ai, int k) { return states + (ai * steps + k) * kStateDim; };
  std::vector<std::size_t> braking_candidates;
  for (std::size_t ai = 0; ai < agents.size(); ++ai) {
    if (!full_future(ai)) continue;
    const double p = ai == 0 ? aug.force_ego_probability : aug.force_agent_probability;
    if (unit(*rng) >= p) continue;
    forced[ai] = 1.0f;
    if (state(ai, h)[kSpeed] > 3.0f) braking_candidates.push_back(ai);
  }
  if (braking_candidates.empty() || unit(*rng) >= aug.brake_probability) return;
  // Vehicles that can be given a counterfactual follower target (brake_followers).
  std::vector<std::size_t> can_follow;
  if (aug.brake_followers)
    for (std::size_t ai = 0; ai < agents.size(); ++ai)
      if (full_future(ai) && attr[ai * kAgentAttrDim + 2 + static_cast<int>(AgentType::kVehicle)] > 0.5f)
        can_follow.push_back(ai);
  auto followed = [&](std::size_t leader) {
    double ahead = 0.0;
    for (std::size_t f : can_follow)
      if (f != leader && leads(state(f, h), state(leader, h), &ahead)) return true;
    return false;
  };
  // A leader fast enough for a synthetic follower counts as followed.
  auto can_get_synthetic = [&](std::size_t ai) {
    return aug.synthetic_follower_probability > 0.0 && state(ai, h)[kSpeed] >= aug.synthetic_follower_min_speed_mps;
  };
  std::vector<std::size_t> with_follower;
  for (std::size_t ai : braking_candidates)
    if (followed(ai) || can_get_synthetic(ai)) with_follower.push_back(ai);
  const auto& pool = with_follower.empty() ? braking_candidates : with_follower;
  std::size_t pick = 0;
  if (aug.brake_speed_exponent > 0.0) {
    std::vector<double> weight;
    for (std::size_t ai : pool) weight.push_back(std::pow(state(ai, h)[kSpeed], aug.brake_speed_exponent));
    pick = std::discrete_distribution<std::size_t>(weight.begin(), weight.end())(*rng);
  } else {
    pick = std::uniform_int_distribution<std::size_t>(0, pool.size() - 1)(*rng);
  }
  const std::size_t lead = pool[pick];
  // A synthetic follower copies the leader's logged motion a time headway behind it, before the
  // leader's future is rewritten; it is driven behind the braking leader below.
  std::optional<std::size_t> synthetic;
  if (can_get_synthetic(lead) && !followed(lead) && unit(*rng) < aug.synthetic_follower_probability) {
    synthetic = place_synthetic_follower(lead, agents.size(), c.max_agents, steps, h, rng, aug, attr, states, valid);
    if (synthetic) forced[*synthetic] = 0.0f;
  }
  // Every agent's states before the rewrite: the reference a reacting follower compares with
  // (only that target reads it).
  std::vector<float> logged;
  if (aug.follower_reacts_to_change)
    logged.assign(states, states + static_cast<std::size_t>(c.max_agents) * steps * kStateDim);
  auto logged_state = [&](std::size_t ai) -> const float* {
    return logged.empty() ? nullptr : logged.data() + ai * steps * kStateDim;
  };
  // The leader's logged path t0 .. t0 + horizon, and the same path driven at a decelerating speed.
  std::vector<float> xs, ys;
  std::vector<double> arc{0.0};
  for (int k = h; k < steps; ++k) {
    xs.push_back(state(lead, k)[kX]), ys.push_back(state(lead, k)[kY]);
    if (k > h) arc.push_back(arc.back() + std::hypot(xs.back() - xs[xs.size() - 2], ys.back() - ys[ys.size() - 2]));
  }
  const double decel = 2.0 + 3.0 * unit(*rng), v0 = state(lead, h)[kSpeed], dt = DynamicsConfig{}.dt_s;
  for (int k = h + 1; k < steps; ++k) {
    const double t = (k - h) * dt, stop = v0 / decel;
    const double travelled = t < stop ? v0 * t - 0.5 * decel * t * t : 0.5 * v0 * stop;
    const PathPoint p = point_along(xs, ys, arc, std::min(travelled, arc.back()));
    float* q = state(lead, k);
    q[kX] = p.x, q[kY] = p.y, q[kCos] = p.c, q[kSin] = p.s;
    q[kSpeed] = static_cast<float>(std::max(0.0, v0 - decel * t));
  }
  std::vector<std::size_t> rewritten{lead};
  if (synthetic) {
    drive_behind(state(*synthetic, 0), state(lead, 0), logged_state(lead), attr[*synthetic * kAgentAttrDim],
                 attr[lead * kAgentAttrDim], h, steps, aug);
    rewritten.push_back(*synthetic);
  }
  // The followers, nearest to a rewritten car first, so a chain brakes behind its own leader.
  auto is_rewritten = [&](std::size_t ai) {
    return std::find(rewritten.begin(), rewritten.end(), ai) != rewritten.end();
  };
  for (;;) {
    double nearest = std::numeric_limits<double>::infinity(), ahead = 0.0;
    std::size_t follower = 0, leader = 0;
    for (std::size_t f : can_follow) {
      if (is_rewritten(f)) continue;
      for (std::size_t l : rewritten)
        if (leads(state(f, h), state(l, h), &ahead) && ahead < nearest) nearest = ahead, follower = f, leader = l;
    }
    if (!std::isfinite(nearest)) break;
    drive_behind(state(follower, 0), state(leader, 0), logged_state(leader), attr[follower * kAgentAttrDim],
                 attr[leader * kAgentAttrDim], h, steps, aug);
    rewritten.push_back(follower);
  }
  for (std::size_t k = 1; k < rewritten.size(); ++k) reacting[rewritten[k]] = 1.0f;  // [0] is the leader
  const float clear2 = static_cast<float>(aug.brake_clear_m * aug.brake_clear_m);
  for (std::size_t ai = 0; ai < agents.size(); ++ai) {
    if (is_rewritten(ai) || forced[ai] > 0.5f) continue;
    for (int k = h + 1; k < steps; ++k)
      for (std::size_t r : rewritten) {
        const float dx = state(ai, k)[kX] - state(r, k)[kX], dy = state(ai, k)[kY] - state(r, k)[kY];
        if (dx * dx + dy * dy < clear2) valid[ai * steps + k] = 0.0f;
      }
  }
}

void WindowDataset::fill_window(const SceneData& sd, int t0, std::mt19937_64* rng,
                                const AugmentConfig& aug, float* states, float* valid, float* attr,
                                float* points, float* pmask, float* forced, float* reacting) const {
  const auto& c = config_;
  const Scenario& sc = sd.scenario;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto chance = [&](double p) { return rng && p > 0.0 && unit(*rng) < p; };

  int centre = sc.ego_index;
  if (chance(aug.recentre_probability)) {
    std::vector<int> candidates;
    for (int i = 0; i < static_cast<int>(sc.tracks.size()); ++i)
      if (sc.tracks[i].valid_at(t0)) candidates.push_back(i);
    centre = candidates[std::uniform_int_distribution<std::size_t>(0, candidates.size() - 1)(*rng)];
  }
  const Track& ct = sc.tracks[centre];
  Se2 frame = Se2::to_frame_of(ct.position_m[t0], ct.heading_rad[t0]);
  if (chance(aug.transform_probability)) {
    std::uniform_real_distribution<double> shift(-aug.max_shift_m, aug.max_shift_m);
    std::uniform_real_distribution<double> yaw(-aug.max_yaw_rad, aug.max_yaw_rad);
    Se2 p;
    p.translation_m = {shift(*rng), shift(*rng)};
    p.yaw_rad = yaw(*rng);
    // Compose p after frame: x' = R_p (R_f x + t_f) + t_p.
    Se2 composed;
    composed.yaw_rad = frame.yaw_rad + p.yaw_rad;
    composed.translation_m = p.apply(frame.translation_m);
    frame = composed;
  }

  const std::vector<int> agents = select_agents(sc, centre, t0, c);

  const int steps = c.steps();
  const int first = t0 - c.history_steps;
  for (std::size_t ai = 0; ai < agents.size(); ++ai) {
    const Track& tr = sc.tracks[agents[ai]];
    for (int k = 0; k < steps; ++k) {
      const int t = first + k;
      if (!tr.valid_at(t)) continue;
      put_logged_state(tr, t, frame, states + (ai * steps + k) * kStateDim);
      valid[ai * steps + k] = 1.0f;
    }
    put_attributes(tr, attr + ai * kAgentAttrDim);
  }

  // NLLS: perturb one agent valid over the whole future at t0 and train on a feasible
  // trajectory that rejoins its log.
  if (chance(aug.nlls_probability)) {
    std::vector<std::size_t> fit;
    for (std::size_t ai = 0; ai < agents.size(); ++ai)
      if (sc.tracks[agents[ai]].valid_over(t0, t0 + c.horizon)) fit.push_back(ai);
    if (!fit.empty()) {
      const std::size_t ai = fit[std::uniform_int_distribution<std::size_t>(0, fit.size() - 1)(*rng)];
      float* s = states + ai * steps * kStateDim;
      auto state_at = [&](int k) {
        const float* q = s + k * kStateDim;
        return AgentState{q[kX], q[kY], q[kCos], q[kSin], q[kSpeed]};
      };
      AgentState start = state_at(c.history_steps);
      std::uniform_real_distribution<double> lat(-1.5, 1.5), dh(-0.25, 0.25), sp(0.8, 1.2);
      const double off = lat(*rng), heading = start.heading_rad() + dh(*rng);
      start.x_m += -start.sin_heading * off;
      start.y_m += start.cos_heading * off;
      start = AgentState::from_pose(start.position(), heading, start.speed_mps * sp(*rng));
      std::vector<AgentState> target;
      for (int k = c.history_steps + 1; k < steps; ++k) target.push_back(state_at(k));
      const auto fitted = nlls_rejoin(start, target, DynamicsConfig{});
      auto put = [&](int k, const AgentState& v) {
        float* q = s + k * kStateDim;
        q[kX] = static_cast<float>(v.x_m), q[kY] = static_cast<float>(v.y_m);
        q[kCos] = static_cast<float>(v.cos_heading), q[kSin] = static_cast<float>(v.sin_heading);
        q[kSpeed] = static_cast<float>(v.speed_mps);
      };
      put(c.history_steps, start);
      for (std::size_t k = 0; k < fitted.size(); ++k) put(c.history_steps + 1 + static_cast<int>(k), fitted[k]);
    }
  }

  if (forced && chance(aug.force_probability)) force_agents(agents, rng, aug, attr, states, valid, forced, reacting);

  // Map: the segments near the centre or near every agent's path (scene frame distances), up to
  // max_polylines, with the traffic lights of t0.
  // kCentre reads only the centre agent's anchor (its position).
  std::vector<std::vector<Vec2>> anchors;
  for (int i : agents) {
    const Track& tr = sc.tracks[i];
    anchors.push_back(path_anchors(tr.position_m[t0], tr.heading_rad[t0], tr.velocity_mps[t0].norm()));
    if (c.map_selection == MapSelection::kCentre) break;
  }
  const auto chosen = select_segments(c.map_selection, sd.segments, anchors, c.map_radius_m, c.max_polylines);
  put_map(sc, sd.segments, chosen, frame, t0, c.points_per_segment, points, pmask);
}

std::vector<int> WindowDataset::window_agents(std::size_t i) const {
  const WindowRef& w = windows_.at(i);
  const Scenario& sc = scenes_.at(static_cast<std::size_t>(w.scene)).scenario;
  return select_agents(sc, sc.ego_index, w.t0, config_);
}

double WindowDataset::fastest_vehicle_mps(std::size_t i) const {
  const WindowRef& w = windows_.at(i);
  const Scenario& sc = scenes_.at(static_cast<std::size_t>(w.scene)).scenario;
  double fastest = 0.0;
  for (int a : window_agents(i))
    if (sc.tracks[a].type == AgentType::kVehicle) fastest = std::max(fastest, sc.tracks[a].velocity_mps[w.t0].norm());
  return fastest;
}

SceneTensors WindowDataset::batch(std::span<const std::size_t> indices, std::mt19937_64* rng,
                                  const AugmentConfig& augment) const {
  const auto& c = config_;
  const long b = static_cast<long>(indices.size()), a = c.max_agents, t = c.steps();
  const long l = c.max_polylines, p = c.points_per_segment;
  SceneTensors out;
  out.states = torch::zeros({b, a, t, kStateDim});
  out.valid = torch::zeros({b, a, t});
  out.attr = torch::zeros({b, a, kAgentAttrDim});
  out.map_points = torch::zeros({b, l, p, kMapPointDim});
  out.map_mask = torch::zeros({b, l, p});
  const bool forcing = rng && augment.force_probability > 0.0;
  if (forcing) out.forced = torch::zeros({b, a}), out.reacting = torch::zeros({b, a});
  for (long i = 0; i < b; ++i) {
    const WindowRef& w = windows_.at(indices[i]);
    fill_window(scenes_[w.scene], w.t0, rng, augment, out.states[i].data_ptr<float>(),
                out.valid[i].data_ptr<float>(), out.attr[i].data_ptr<float>(),
                out.map_points[i].data_ptr<float>(), out.map_mask[i].data_ptr<float>(),
                forcing ? out.forced[i].data_ptr<float>() : nullptr,
                forcing ? out.reacting[i].data_ptr<float>() : nullptr);
    // A non-finite number in a valid sample would silently poison training: name the scene.
    auto finite = [&](const torch::Tensor& t, const char* what) {
      if (!torch::isfinite(t[i]).all().item<bool>())
        IMAPSIM_FAIL(scenes_[w.scene].scenario.source, ": non-finite ", what, " in the window at step ", w.t0);
    };
    finite(out.states, "agent state"), finite(out.attr, "agent size"), finite(out.map_points, "map point");
  }
  return out;
}

}  // namespace imapsim::learning
