#pragma once
// The episode both closed-loop evaluations run (eval closed-loop, eval sim-agents): one controller
// drives the ego and the other agents of `types` within `radius_m` of it, everyone else replays
// the log, nobody is removed on a collision or on leaving the road, and no observation vectors are
// built (controllers read the world through WorldView; only Python-driven agents need them).
#include <string>
#include <vector>

#include "env/env_config.h"

namespace imapsim::apps::eval {

inline EnvConfig closed_loop_config(const std::string& name, const Scenario& scene, int start_step, int steps,
                                    const ControllerSpec& spec, std::vector<AgentType> types, double radius_m) {
  EnvConfig config;
  config.name = name;
  config.scene = scene.source;
  config.start_step = start_step;
  config.episode_steps = steps;
  config.agents.ego = spec;
  config.agents.others = spec;
  config.agents.others_types = std::move(types);
  config.agents.others_radius_m = radius_m;
  config.agents.rest.name = kLogReplay;
  config.termination.on_collision = false;
  config.termination.on_offroad = false;
  config.observation.max_agents = 0;
  config.observation.max_road_points = 0;
  return config;
}

}  // namespace imapsim::apps::eval
