#pragma once
// The pure core of the engine: Step(Scenario, EnvState, actions) -> EnvState. Env wraps it;
// planners and batch tools can call it on their own states without touching a live Env.
#include <span>

#include "env/dynamics.h"
#include "env/env_state.h"
#include "env/scenario.h"

namespace imapsim {

class CollisionChecker;

// The state at log step `step`: every track valid there is present, on its recorded state.
EnvState log_state(const Scenario& scenario, int step);

// Recorded state of track `index` at `step` (speed = |velocity|). Contract: valid there.
AgentState logged_agent_state(const Scenario& scenario, int index, int step);

// Box of track `index` in state `s`.
OrientedBox agent_box(const Scenario& scenario, int index, const AgentState& s);

// Advances every agent by one step into `next` (which may not alias `prev`):
// - replayed[i] != 0: placed on the log at prev.step + 1, present iff the log is valid there;
// - otherwise, if present: Euler unicycle step with actions[i] (already inside the bounds).
// actions.size() == replayed.size() == number of tracks. Collision flags are cleared.
void advance(const Scenario& scenario, std::span<const std::uint8_t> replayed, const EnvState& prev,
             std::span<const Action> actions, const DynamicsConfig& dynamics, EnvState& next);

// Fills collided, offroad and collision_pairs of `state` with the checker (FCL).
void detect_collisions(const Scenario& scenario, CollisionChecker& checker, EnvState& state);

}  // namespace imapsim
