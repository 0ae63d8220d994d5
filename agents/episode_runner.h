#pragma once
// Runs an Env with the controllers its config assigns: builds one controller per distinct
// (name, params) in the assignment, asks each for its live agents' actions every step. Agents
// named `external` get no controller: their actions come from the caller of step() (a Python
// policy, an RL trainer), the others keep their YAML controllers.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "agents/controller.h"
#include "agents/registry.h"
#include "env/env.h"

namespace imapsim {

struct EpisodeResult {
  EpisodeMetrics metrics;
  AgentMap<double> returns;  // summed reward per simulated agent
  double wall_s = 0;
};

class EpisodeRunner {
 public:
  // `env` must outlive the runner. Unknown controller names are errors listing the known ones.
  // `external`: track indices driven by the caller (each must be simulated, not log-replayed).
  explicit EpisodeRunner(Env& env, std::vector<int> external = {});
  ~EpisodeRunner();

  // Resets the env with `seed` (and `options`) and every controller with a seed drawn from the
  // env's rng.
  ResetResult reset(std::uint64_t seed, const ResetOptions& options = {});
  // One env step (no-op returning false when the episode is over). `external_actions` holds one
  // action per live external agent; an action for any other agent is an Error naming it.
  bool step(const AgentMap<Action>& external_actions = {});
  // reset + steps until done; `on_step` (optional) is called after reset and after every step.
  EpisodeResult run(std::uint64_t seed, int max_steps = -1, const std::function<void(Env&)>& on_step = {});

  // Controller name driving each track (as configured).
  const std::vector<std::string>& roles() const { return env_.model()->roles(); }
  // The last step's result, with each agent's controller stats in infos[id].extra (empty
  // before the first step).
  const StepResult& last_step() const { return last_; }
  const std::vector<int>& external() const { return external_; }
  // Summed reward per simulated agent since the last reset.
  const AgentMap<double>& returns() const { return returns_; }
  // The controller driving track `index` (nullptr for log-replayed and external tracks).
  const Controller* controller_of(int index) const;
  // Every controller's overlays for the current frame (to pass to Env::render).
  std::vector<TrajectoryOverlay> overlays() const;

 private:
  struct Group {
    std::unique_ptr<Controller> controller;
    std::vector<int> agents;  // track indices, ascending
  };
  Env& env_;
  std::vector<Group> groups_;
  std::vector<int> external_;  // ascending
  AgentMap<double> returns_;
  StepResult last_;
};

ControllerParams to_controller_params(const ControllerSpec& spec);

}  // namespace imapsim
