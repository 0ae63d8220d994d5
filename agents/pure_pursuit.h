#pragma once
// Pure-pursuit steering (Coulter 1992), the one steering law of the project's rule-based drivers:
// the IDM's lane following and the planners' reference guess. The yaw rate puts the unicycle on
// the circle through its position, tangent to its heading, through a goal point one look-ahead
// distance along the path.
#include <algorithm>

#include "env/core/geometry.h"

namespace imapsim {

// The look-ahead distance: `time_s` of travel at `speed_mps`, clamped to [min_m, max_m].
inline double pursuit_lookahead_m(double speed_mps, double time_s, double min_m, double max_m) {
  return std::clamp(time_s * speed_mps, min_m, max_m);
}

// 2 v sin(alpha) / L toward the goal `to_goal` (goal minus position, L its length, alpha its angle
// off the unit `heading`); 0 with the goal at the position.
inline double pure_pursuit_yaw_rate(Vec2 heading, Vec2 to_goal, double speed_mps) {
  const double dist = to_goal.norm();
  if (!(dist > 1e-9)) return 0.0;
  const double sin_alpha = heading.cross(to_goal) / dist;
  return 2.0 * speed_mps * sin_alpha / dist;
}

}  // namespace imapsim
