#pragma once
// Controllers drive agents: given a read-only view of the world they produce one action per
// agent they control. An episode assigns a controller to each agent by name (scenario YAML);
// make_controller (agents/registry.h) builds one from its name and options.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "env/draw/scene_drawing.h"
#include "env/dynamics.h"
#include "env/world_view.h"

namespace imapsim {

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;

  // Called once per episode, after Env::reset, with the track indices it controls.
  virtual void reset(const WorldView& world, std::span<const int> agents, std::uint64_t seed) = 0;

  // Actions for `agents` (a subset, same order as given at reset, of those still present) at
  // world.now(). out.size() == agents.size(). Actions may exceed the bounds: the Env clips them.
  virtual void act(const WorldView& world, std::span<const int> agents, std::span<Action> out) = 0;

  // Numbers about the last act() for the info of the agents it drove (a planner: "plan_time_s",
  // "planned" = 1 when it planned at this step, ...). EpisodeRunner copies them into
  // AgentInfo::extra. Default: none.
  virtual void stats(std::map<std::string, double>& out) const { (void)out; }
  // What the controller wants drawn on the current frame (scene frame): a planner's plan, its
  // predictions of the others, its CEM samples. Default: nothing.
  virtual void overlays(std::vector<TrajectoryOverlay>& out) const { (void)out; }
};

}  // namespace imapsim
