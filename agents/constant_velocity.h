#pragma once
// Constant velocity: every agent keeps the speed and heading it had at reset. Under the
// unicycle model that is simply the zero action (no acceleration, no yaw rate), so act() writes
// zeros and needs no state.
//
// Parameter `yaw_rate_from_history` (0 or 1, default 0): when 1, each agent instead keeps the
// yaw rate estimated from its last two logged steps before reset (constant turn rate and
// speed); agents without two valid logged steps there get 0.
#include <vector>

#include "agents/controller.h"

namespace imapsim {

struct ControllerParams;

class ConstantVelocityController final : public Controller {
 public:
  ConstantVelocityController() = default;
  explicit ConstantVelocityController(const ControllerParams& params);

  std::string name() const override { return "constant_velocity"; }
  void reset(const WorldView& world, std::span<const int> agents, std::uint64_t seed) override;
  void act(const WorldView& world, std::span<const int> agents, std::span<Action> out) override;

  bool yaw_rate_from_history() const { return yaw_rate_from_history_; }

 private:
  bool yaw_rate_from_history_ = false;
  std::vector<double> yaw_rate_radps_;  // per track index, filled at reset
};

}  // namespace imapsim
