#include "env/dynamics.h"

#include <algorithm>
#include <cmath>

#include "env/core/error.h"

namespace imapsim {

double AgentState::heading_rad() const { return std::atan2(sin_heading, cos_heading); }

AgentState AgentState::from_pose(Vec2 p, double heading, double speed) {
  return {p.x, p.y, std::cos(heading), std::sin(heading), speed};
}

bool clip_action(Action& a, const DynamicsConfig& c) {
  const Action before = a;
  a.accel_mps2 = std::clamp(a.accel_mps2, -c.max_accel_mps2, c.max_accel_mps2);
  a.yaw_rate_radps = std::clamp(a.yaw_rate_radps, -c.max_yaw_rate_radps, c.max_yaw_rate_radps);
  return !(a == before);
}

AgentState step_unicycle(const AgentState& s, const Action& a, const DynamicsConfig& c) {
  const double dt = c.dt_s;
  const double dphi = a.yaw_rate_radps * dt;
  const double cd = std::cos(dphi), sd = std::sin(dphi);
  AgentState n;
  n.x_m = s.x_m + dt * s.speed_mps * s.cos_heading;
  n.y_m = s.y_m + dt * s.speed_mps * s.sin_heading;
  n.cos_heading = s.cos_heading * cd - s.sin_heading * sd;
  n.sin_heading = s.sin_heading * cd + s.cos_heading * sd;
  n.speed_mps = std::max(c.min_speed_mps, s.speed_mps + dt * a.accel_mps2);
  return n;
}

void step_unicycle(std::span<const AgentState> states, std::span<const Action> actions,
                   const DynamicsConfig& c, std::span<AgentState> next) {
  IMAPSIM_CHECK(states.size() == actions.size() && states.size() == next.size(),
                "batched step sizes differ");
  for (std::size_t i = 0; i < states.size(); ++i) next[i] = step_unicycle(states[i], actions[i], c);
}

}  // namespace imapsim
