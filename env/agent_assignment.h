#pragma once
// Which controller drives each track of a scene, by the config's rules (agents.ego, .others
// within others_radius_m of the ego at the start step, .overrides, .rest): the part of
// SceneModel::compile that a caller may need before it decides on the final config (the Python
// DrivenEnv reads which agents are simulated, then hands some of them to Python), without
// building the geometry a compiled model holds.
#include <cstdint>
#include <string>
#include <vector>

#include "env/env_config.h"
#include "env/scenario.h"

namespace imapsim {

struct AgentAssignmentResult {
  std::vector<ControllerSpec> controllers;  // per track
  std::vector<int> others;                  // track indices of the "others" set (rule and overrides)
};

// The scenario's ego must be chosen (ego_index >= 0). Throws Error naming an override id the
// scene does not have.
AgentAssignmentResult assign_agents(const AgentAssignment& rules, const Scenario& scenario, int start_step,
                                    const std::string& config_name);

// Ids of the tracks not log-replayed under `controllers` and valid at `step`, ascending.
std::vector<std::int64_t> simulated_ids(const Scenario& scenario, const std::vector<ControllerSpec>& controllers, int step);

}  // namespace imapsim
