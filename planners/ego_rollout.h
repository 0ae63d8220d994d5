#pragma once
// RolloutEgoVehicle of Algorithms 1 and 2: the ego's states under candidate action sequences,
// through the same differentiable unicycle as the policy (learning/torch_unicycle.h, itself
// the Euler step of env/dynamics), so that a plan executed by the engine follows the states the
// planner scored.
#include <torch/torch.h>

#include "env/dynamics.h"

namespace imapsim::planners {

// state0 [5] (x, y, cos, sin, v) and actions [M, H, 2] (inside the bounds) -> states [M, H, 5]
// at steps 1..H.
torch::Tensor rollout_ego(const torch::Tensor& state0, const torch::Tensor& actions, const DynamicsConfig& dynamics);

}  // namespace imapsim::planners
