#pragma once
// Differentiable unicycle in LibTorch: the same Euler step as env/dynamics.cc step_unicycle,
// batched over any leading dimensions, so that training can back-propagate through rollouts.
#include <torch/torch.h>

#include "env/dynamics.h"

namespace imapsim::learning {

// State layout of the last dimension (matches imapsim::AgentState).
enum StateIndex : int { kX = 0, kY = 1, kCos = 2, kSin = 3, kSpeed = 4 };
inline constexpr int kStateDim = 5;
// Action layout: [accel_mps2, yaw_rate_radps].
inline constexpr int kActionDim = 2;

// One step: states [..., 5], actions [..., 2] (already inside the bounds, as the squashed
// policy guarantees) -> next states [..., 5]. Speed is clamped at config.min_speed_mps with
// relu, which keeps a gradient wherever the clamp is inactive (as the engine's std::max).
torch::Tensor unicycle_step(const torch::Tensor& states, const torch::Tensor& actions,
                            const DynamicsConfig& config);

// The constant-velocity prediction (the unicycle with zero action, in closed form), the one every
// constant-velocity baseline and metric uses: from states s0 [..., 5], the states after
// k = 1..horizon steps of dt_s, [..., horizon, 5]: x + k dt v cos, y + k dt v sin, heading and
// speed held.
torch::Tensor constant_velocity_rollout(const torch::Tensor& s0, int horizon, double dt_s);

// Conversions for tests and controllers: one AgentState per row of a [N, 5] tensor.
torch::Tensor to_tensor(const std::vector<AgentState>& states, torch::Dtype dtype = torch::kFloat64);
std::vector<AgentState> to_states(const torch::Tensor& states);

}  // namespace imapsim::learning
