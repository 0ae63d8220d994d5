#pragma once
// Read-only view of a running episode handed to controllers and planners.
#include <span>

#include "env/dynamics.h"
#include "env/env_state.h"
#include "env/scenario.h"

namespace imapsim {

struct WorldView {
  const Scenario& scenario;           // re-centred on the ego at the start step
  const DynamicsConfig& dynamics;
  std::span<const EnvState> history;  // every state since reset, history.back() is now
  int start_step = 0;                 // log step at which the episode started

  const EnvState& now() const { return history.back(); }
};

}  // namespace imapsim
