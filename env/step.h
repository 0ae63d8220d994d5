#pragma once
// The pure core of the engine. Env wraps it; planners, batch tools and vector environments can
// call it on their own states without a live Env:
// - advance + detect_collisions: dynamics and contacts (Scenario, EnvState, actions) -> EnvState;
// - initial_state + evaluate_step: whole episodes with rewards and termination,
//   (SceneModel, EnvState, actions, StepWorkspace) -> StepOutcome.
// The workspace is working memory only: the same model, state and actions give the same outcome
// with any workspace of that model.
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "env/dynamics.h"
#include "env/env_state.h"
#include "env/scenario.h"

namespace imapsim {

class CollisionChecker;
class SceneModel;
struct StepWorkspace;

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

// Fills collided, offroad and collision_pairs of `state` with the checker (FCL); `boxes` is
// scratch space.
void detect_collisions(const Scenario& scenario, CollisionChecker& checker, EnvState& state,
                       std::vector<OrientedBox>& boxes);

// Why an agent left the episode at a step.
enum class EndReason : std::uint8_t { kNone = 0, kCollision, kOffroad, kTimeLimit, kLogEnd };
// "", "collision", "offroad", "time_limit", "log_end" (AgentInfo::end_reason).
const char* end_reason_name(EndReason reason);
inline bool is_termination(EndReason r) { return r == EndReason::kCollision || r == EndReason::kOffroad; }
inline bool is_truncation(EndReason r) { return r == EndReason::kTimeLimit || r == EndReason::kLogEnd; }

// The episode's first state at `start_step`: every valid track on its log, the simulated ones
// (not log-replayed) live, optionally displaced by Gaussian noise of `position_noise_m` per axis
// drawn from `rng` (in track order, x then y), collisions detected, progress along the logged
// paths initialised. end_step = min(start + episode_steps, last log step). Errors name the scene
// and the value for a start outside the log or a negative or non-finite noise.
EnvState initial_state(const SceneModel& model, int start_step, double position_noise_m, std::mt19937_64& rng,
                       StepWorkspace& workspace);

struct StepOutcome {
  EnvState next;
  // Per track; only the agents live in the state before the step have entries that mean
  // anything (the others are 0 / kNone).
  std::vector<double> rewards;
  std::vector<EndReason> end_reasons;     // kNone: still live in `next`
  std::vector<std::uint8_t> clipped;      // the action was outside the dynamics bounds
  bool time_up = false;                   // next.step reached end_step
};

// One step of the episode: clips the live agents' actions (actions[i] for track i; the others
// are not read), advances, removes finished agents from the world, detects collisions, and
// scores every live agent (RewardConfig) and decides its termination (TerminationConfig) and
// truncation (end_step). Contract: actions.size() == tracks, finite for live agents (Env checks
// and names the agent).
StepOutcome evaluate_step(const SceneModel& model, const EnvState& state, std::span<const Action> actions,
                          StepWorkspace& workspace);

}  // namespace imapsim
