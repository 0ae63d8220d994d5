#pragma once
// Unicycle dynamics of the paper (appendix A), Euler forward:
//   X' = v cos(phi), Y' = v sin(phi), phi' = r, v' = alpha.
// State s = [X, Y, cos(phi), sin(phi), v]; action a = [alpha, r].
#include <span>

#include "env/core/geometry.h"

namespace imapsim {

struct AgentState {
  double x_m = 0.0;
  double y_m = 0.0;
  double cos_heading = 1.0;
  double sin_heading = 0.0;
  double speed_mps = 0.0;

  Vec2 position() const { return {x_m, y_m}; }
  double heading_rad() const;
  static AgentState from_pose(Vec2 position, double heading_rad, double speed_mps);
  friend bool operator==(const AgentState&, const AgentState&) = default;
};

struct Action {
  double accel_mps2 = 0.0;      // alpha
  double yaw_rate_radps = 0.0;  // r
  friend bool operator==(const Action&, const Action&) = default;
};

struct DynamicsConfig {
  double dt_s = 0.1;
  double max_accel_mps2 = 5.0;     // alpha in [-max, max]
  double max_yaw_rate_radps = 1.0; // r in [-max, max]
  double min_speed_mps = 0.0;      // no reversing: the logs never reverse
  friend bool operator==(const DynamicsConfig&, const DynamicsConfig&) = default;
};

// Clips an action to the bounds; returns true when anything was clipped.
bool clip_action(Action& action, const DynamicsConfig& config);

// One Euler step with an action already inside the bounds. The heading update rotates
// (cos, sin) by r*dt, which equals cos/sin of (phi + r*dt) and keeps the pair unit length;
// the differentiable torch model in agents/imap implements the same formula.
AgentState step_unicycle(const AgentState& s, const Action& a, const DynamicsConfig& config);

// Batched version: next[i] = step_unicycle(states[i], actions[i]).
void step_unicycle(std::span<const AgentState> states, std::span<const Action> actions,
                   const DynamicsConfig& config, std::span<AgentState> next);

}  // namespace imapsim
