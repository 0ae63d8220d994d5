#pragma once
// The episode config the synthetic-scene engine tests share: every vehicle within 100 m of the
// ego, ego included, driven by an external controller "any" for 60 steps.
#include "env/env_config.h"

namespace imapsim::testing {

inline EnvConfig synthetic_env_config() {
  EnvConfig c;
  c.name = "synthetic";
  c.agents.ego.name = "any";
  c.agents.others.name = "any";
  c.agents.others_radius_m = 100;
  c.episode_steps = 60;
  return c;
}

}  // namespace imapsim::testing
