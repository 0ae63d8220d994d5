#pragma once
// Everything that changes during an episode. The SceneModel it refers to stays immutable; the
// pure step (env/step.h) maps (SceneModel, EnvState, actions) to the next EnvState.
#include <cstdint>
#include <utility>
#include <vector>

#include "env/dynamics.h"

namespace imapsim {

// Geometry of one agent as the collision checker and renderer see it.
struct OrientedBox {
  Vec2 center_m;
  double cos_heading = 1.0;
  double sin_heading = 0.0;
  double length_m = 0.0;  // along the heading
  double width_m = 0.0;
};

struct EnvState {
  int step = 0;                         // absolute log step index of this state
  int start_step = 0;                   // log step the episode started at
  int end_step = 0;                     // log step at which the episode is truncated
  std::vector<AgentState> agents;       // one per Scenario track, same index
  std::vector<std::uint8_t> present;    // agent exists in the simulation now
  std::vector<std::uint8_t> collided;   // overlaps another present agent now
  std::vector<std::uint8_t> offroad;    // crosses a road edge now
  std::vector<std::pair<int, int>> collision_pairs;  // overlapping agents now, i < j, sorted
  std::vector<Action> actions;          // action (after clipping) that led to this state
  // Episode bookkeeping, per track (empty in a bare log_state()):
  std::vector<std::uint8_t> live;       // an API agent that has not terminated or been truncated
  std::vector<double> progress_m;       // arc length along its logged path at this state
  std::vector<int> path_hint;           // segment of that projection (where the next search starts)
};

}  // namespace imapsim
