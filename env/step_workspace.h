#pragma once
// StepWorkspace: the mutable working memory of one environment (or one thread) stepping a
// SceneModel: its collision checker (sharing the model's road-edge geometry, holding this
// episode's agent boxes), its range sensor, and scratch buffers. Nothing in it outlives a step
// as state: the episode's state is the EnvState, so a workspace can be reused across episodes
// and reset() needs no cleanup. One workspace must not be used by two threads at once.
#include <memory>
#include <vector>

#include "env/collision/collision_checker.h"
#include "env/dynamics.h"
#include "env/env_state.h"
#include "env/observation.h"
#include "env/scene_model.h"
#include "env/sensors/range_sensor.h"

namespace imapsim {

struct StepWorkspace {
  // A checker on the model's road edges; a range sensor when the model's observation has rays.
  explicit StepWorkspace(const SceneModel& model);

  CollisionChecker checker;            // on the model's RoadEdgeGeometry
  std::unique_ptr<RangeSensor> lidar;  // on the model's RoadEdgeRays; null without rays
  ObservationScratch observation;
  std::vector<OrientedBox> boxes;
  std::vector<Action> applied;
  std::vector<Action> requested;   // Env::step: per track, the caller's actions before clipping
  std::vector<AgentId> still_live;  // Env::step: the agents live after the step
  std::vector<float> ranges;
  std::vector<double> ranges_m;
};

}  // namespace imapsim
