#include "agents/log_replay.h"

#include "agents/registry.h"
#include "env/core/error.h"

namespace imapsim {

LogReplayController::LogReplayController(const ControllerParams&) {}

void LogReplayController::reset(const WorldView&, std::span<const int>, std::uint64_t) {}

void LogReplayController::act(const WorldView&, std::span<const int>, std::span<Action>) {
  IMAPSIM_CHECK(false, "LogReplayController::act called: log-replay agents are placed on the "
                       "log by the Env (controller name log_replay) and never produce actions");
}

}  // namespace imapsim
