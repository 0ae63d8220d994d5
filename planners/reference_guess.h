#pragma once
// A first guess for the CEM when the task has a reference path: the action sequence with which
// a pure-pursuit driver would follow the reference at the target speed. The CEM samples white
// noise around its mean, so a plan that must turn from its first step is far from a straight
// warm start: in scenarios/planning/08 (a 29 degree bend) the first plan's search never found
// the bend and left the road (reward -164), while the logged route scored -12. Starting the
// search from this guess where it scores higher than the warm start (planner.h, start_search)
// costs one predictor call of two rows per plan.
#include <optional>

#include <torch/torch.h>

#include "env/dynamics.h"

namespace imapsim::planners {

struct ReferenceGuessConfig {
  // Look-ahead distance = clamp(pursuit_time_s * v, pursuit_min_m, pursuit_max_m), as the IDM
  // controller steers (agents/idm.h).
  double pursuit_time_s = 1.0;
  double pursuit_min_m = 5.0;
  double pursuit_max_m = 25.0;
  // Speed held by a proportional acceleration (v* - v) / speed_time_s, within +-max_accel.
  double speed_time_s = 1.0;
  double max_accel_mps2 = 2.0;
};

// state0 [5] (x, y, cos, sin, v) and reference [P >= 2, 2] in the planning frame -> actions
// [H, 2] (acceleration, yaw rate) inside the bounds of `dynamics`, dtype of state0. Without a
// target speed the speed of state0 is held.
torch::Tensor reference_guess(const torch::Tensor& state0, const torch::Tensor& reference, int horizon,
                              std::optional<double> target_speed_mps, const DynamicsConfig& dynamics,
                              const ReferenceGuessConfig& config = {});

}  // namespace imapsim::planners
