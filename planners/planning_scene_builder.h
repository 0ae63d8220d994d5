#pragma once
// Builds a planner's view of the world at one step (learning::PredictionScene, learning/predictor.h) from the Env's
// WorldView: the ego-centred planning frame at its current (executed) state, the ego in row 0
// and the nearest present agents within a radius, their 1 s of history (executed states after
// the episode's start step, logged before it, as the imap controller reads them), their logged
// future after the current step (what the log-replay predictor replays and SAMPP*(plan) reads
// the ego's slots of), attributes, and the nearest map segments with the lights of this step.
// The featurisation is learning/featurize.h, the code the policy was trained on.
#include <vector>

#include "learning/featurize.h"
#include "env/world_view.h"
#include "learning/predictor.h"

namespace imapsim::planners {

struct SceneBuildOptions {
  int history_steps = 10;  // the policy's (its window's history_steps)
  int future_steps = 50;   // logged future slots after the current step
  int max_agents = 8;      // the ego included
  double agent_radius_m = 50.0;
  int max_polylines = 96;
  int points_per_segment = 20;
  double map_radius_m = 80.0;
  learning::MapSelection map_selection = learning::MapSelection::kCentre;  // the policy window's
};

class PlanningSceneBuilder {
 public:
  // Splits the scenario's map into segments once. Throws ContractError on bad options.
  PlanningSceneBuilder(const Scenario& scenario, const SceneBuildOptions& options);

  // The scene of track `ego` (present at world.now()) at world.now().step.
  learning::PredictionScene build(const WorldView& world, int ego);

  const SceneBuildOptions& options() const { return options_; }
  // Of the last build(): track index of each A row (the ego first) and the planning frame.
  const std::vector<int>& rows() const { return rows_; }
  const Se2& frame() const { return frame_; }

 private:
  const Scenario* scenario_;
  SceneBuildOptions options_;
  std::vector<learning::MapSegment> segments_;
  std::vector<int> rows_;
  Se2 frame_;
};

}  // namespace imapsim::planners
