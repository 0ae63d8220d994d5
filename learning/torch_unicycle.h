#pragma once
// Differentiable unicycle in LibTorch: the same Euler step as env/dynamics.cc step_unicycle,
// batched over any leading dimensions, so that training can back-propagate through rollouts.
#include <cmath>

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
// With nothing for autograd to record (grad mode off, or no input requiring grad), float32 CPU
// tensors and the same leading shape, it runs as one loop over the rows with the same operations
// in the same order (equal to the op path except where ATen's vectorised cos and sin round
// differently, by at most 1 ulp); float64 always runs the ops.
torch::Tensor unicycle_step(const torch::Tensor& states, const torch::Tensor& actions,
                            const DynamicsConfig& config);

// unicycle_step's arithmetic on one row, for loops over plain arrays (the step's inference path,
// and rollouts that write their states in place): states s[5], action a[2] -> out[5] (out may
// not alias s). The same operations in the same order as the op path, in T, with dt and the
// minimum speed rounded to T first as ATen does with a scalar operand.
template <typename T>
inline void unicycle_step_row(const T* s, const T* a, T* out, const DynamicsConfig& c) {
  const T dt = static_cast<T>(c.dt_s), vmin = static_cast<T>(c.min_speed_mps);
  const T dphi = a[1] * dt;
  const T cd = std::cos(dphi), sd = std::sin(dphi);
  const T x = s[kX], y = s[kY], ch = s[kCos], sh = s[kSin], v = s[kSpeed];
  out[kX] = x + dt * v * ch;
  out[kY] = y + dt * v * sh;
  out[kCos] = ch * cd - sh * sd;
  out[kSin] = sh * cd + ch * sd;
  const T moved = v + dt * a[0] - vmin;
  out[kSpeed] = (moved < T(0) ? T(0) : moved) + vmin;  // relu: NaN stays NaN
}

// Steps 1..H of the unicycle from states s0 [..., 5] under actions [..., H, 2] (the same leading
// dimensions): [..., H, 5], each step unicycle_step's. Without autograd to record it is one loop
// (as unicycle_step then is), else H steps of ops.
torch::Tensor unicycle_rollout(const torch::Tensor& s0, const torch::Tensor& actions, const DynamicsConfig& config);

// The constant-velocity prediction (the unicycle with zero action, in closed form), the one every
// constant-velocity baseline and metric uses: from states s0 [..., 5], the states after
// k = 1..horizon steps of dt_s, [..., horizon, 5]: x + k dt v cos, y + k dt v sin, heading and
// speed held.
torch::Tensor constant_velocity_rollout(const torch::Tensor& s0, int horizon, double dt_s);

// Conversions for tests and controllers: one AgentState per row of a [N, 5] tensor.
torch::Tensor to_tensor(const std::vector<AgentState>& states, torch::Dtype dtype = torch::kFloat64);
std::vector<AgentState> to_states(const torch::Tensor& states);

}  // namespace imapsim::learning
