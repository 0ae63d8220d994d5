#include "planners/reference_guess.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "agents/pure_pursuit.h"
#include "env/core/error.h"
#include "env/core/polyline.h"
#include "planners/reference_path.h"

namespace imapsim::planners {

namespace {

// The point `ahead_m` beyond the projection of `p` on the polyline (past its end, along the
// last segment).
Vec2 look_ahead(const std::vector<Vec2>& line, Vec2 p, double ahead_m) {
  const PolylinePoint c = closest_on_polyline(line, p);
  const std::size_t best = static_cast<std::size_t>(c.segment);
  const double best_u = c.u;
  double left = ahead_m;
  Vec2 at = line[best] + best_u * (line[best + 1] - line[best]);
  for (std::size_t k = best; k + 1 < line.size(); ++k) {
    const double rest = (line[k + 1] - at).norm();
    if (rest >= left || k + 2 == line.size()) {
      const Vec2 d = line[k + 1] - line[k];
      const double n = d.norm();
      return n > 0.0 ? at + (left / n) * d : at;
    }
    left -= rest;
    at = line[k + 1];
  }
  return at;
}

}  // namespace

torch::Tensor reference_guess(const torch::Tensor& state0, const torch::Tensor& reference, int horizon,
                              std::optional<double> target_speed_mps, const DynamicsConfig& dynamics,
                              const ReferenceGuessConfig& c) {
  IMAPSIM_CHECK(state0.numel() == 5, "reference guess: state must hold 5 values, got ", state0.sizes());
  IMAPSIM_CHECK(reference.dim() == 2 && reference.size(0) >= 2 && reference.size(1) == 2,
                "reference guess: reference must be [P >= 2, 2], got ", reference.sizes());
  IMAPSIM_CHECK(horizon >= 1, "reference guess: horizon ", horizon);
  const auto s = state0.detach().to(torch::kFloat64).contiguous().reshape({5});
  const auto r = reference.detach().to(torch::kFloat64).contiguous();
  std::vector<Vec2> line;
  for (long k = 0; k < r.size(0); ++k) line.push_back({r[k][0].item<double>(), r[k][1].item<double>()});
  const double* q = s.data_ptr<double>();
  AgentState state{q[0], q[1], q[2], q[3], q[4]};
  const double target = target_speed_mps.value_or(state.speed_mps);
  auto out = torch::zeros({horizon, 2}, torch::kFloat64);
  auto acc = out.accessor<double, 2>();
  for (int k = 0; k < horizon; ++k) {
    const double v = state.speed_mps;
    const double ahead = pursuit_lookahead_m(std::abs(v), c.pursuit_time_s, c.pursuit_min_m, c.pursuit_max_m);
    const Vec2 goal = look_ahead(line, state.position(), ahead);
    Action a;
    // A speed floor keeps the guess turning toward the reference when standing.
    a.yaw_rate_radps = pure_pursuit_yaw_rate({state.cos_heading, state.sin_heading}, goal - state.position(), std::max(v, 1.0));
    a.accel_mps2 = std::clamp((target - v) / c.speed_time_s, -c.max_accel_mps2, c.max_accel_mps2);
    clip_action(a, dynamics);
    acc[k][0] = a.accel_mps2, acc[k][1] = a.yaw_rate_radps;
    state = step_unicycle(state, a, dynamics);
  }
  return out.to(state0.scalar_type());
}

}  // namespace imapsim::planners
