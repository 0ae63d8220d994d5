#pragma once
// Log replay: non-reactive, the agents follow the recording exactly (ADE = 0). The Env places
// agents assigned kLogReplay on their logged states itself (env/env_config.h), so act() is never
// called; calling it is a contract violation. The class exists so the name is in the registry.
#include "agents/controller.h"

namespace imapsim {

struct ControllerParams;

class LogReplayController final : public Controller {
 public:
  // Takes no parameters (any given one is reported by make_controller's check).
  LogReplayController() = default;
  explicit LogReplayController(const ControllerParams& params);

  std::string name() const override { return "log_replay"; }
  void reset(const WorldView& world, std::span<const int> agents, std::uint64_t seed) override;
  // Throws ContractError: the Env replays the log for these agents without asking.
  void act(const WorldView& world, std::span<const int> agents, std::span<Action> out) override;
};

}  // namespace imapsim
