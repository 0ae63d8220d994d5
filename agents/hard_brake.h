#pragma once
// Hard brake: every agent it drives brakes at a constant deceleration to a stop and then stands
// still, steering along the curvature of its own logged path meanwhile, so that a vehicle on a
// curved lane stays in its lane while it stops. `imapsim bench reactivity` puts it on the leader
// of a follower-leader pair to see whether the follower reacts.
//
// Parameters (scenario YAML / ControllerParams):
//   decel_mps2  deceleration in m/s^2, > 0 (default 4). The Env clips it to the dynamics'
//               max_accel_mps2 like any action.
//   accel_mps2  instead of braking, accelerate at this rate (> 0) along the same path: the
//               other half of the reactivity bench's paired-leader probe (a leader braking vs
//               one accelerating). Not together with decel_mps2.
//
// The acceleration is -min(decel, v / dt): the last braking step ends exactly at speed 0 and a
// stopped agent gets 0, so the controller never asks to reverse (the unicycle would clamp the
// speed at min_speed_mps anyway; this keeps the reported actions honest too).
// Yaw rate = speed x the logged heading change per metre at the distance travelled since reset
// (the logged sample pair spanning it; pairs closer than 0.2 m apart, where the car was nearly
// stopped, give no usable curvature and count as straight). Past the end of the log: straight.
#include <map>
#include <memory>
#include <vector>

#include "agents/controller.h"

namespace imapsim {

struct ControllerParams;

class HardBrakeController final : public Controller {
 public:
  HardBrakeController() = default;
  explicit HardBrakeController(const ControllerParams& params);

  std::string name() const override { return "hard_brake"; }
  void reset(const WorldView& world, std::span<const int> agents, std::uint64_t seed) override;
  void act(const WorldView& world, std::span<const int> agents, std::span<Action> out) override;

  double decel_mps2() const { return decel_; }
  // > 0 when the agent accelerates instead (accel_mps2).
  double accel_mps2() const { return accel_; }

 private:
  struct Path {
    std::vector<double> s, heading;  // arc length from the reset pose, logged heading there
    double travelled_m = 0.0;
  };
  double decel_ = 4.0;
  double accel_ = 0.0;
  std::map<int, Path> paths_;  // per track index
};

// The registry's factory (agents/registry.cc registers it with the built-ins).
std::unique_ptr<Controller> make_hard_brake_controller(const ControllerParams& params);

}  // namespace imapsim
