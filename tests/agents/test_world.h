#pragma once
// A hand-built world for controller tests: a Scenario with straight-line logs, a growing
// history of EnvStates and a unicycle step, standing in for the Env.
#include <cmath>
#include <vector>

#include "env/dynamics.h"
#include "env/env_state.h"
#include "env/scenario.h"
#include "env/world_view.h"

namespace imapsim::testing {

inline Polyline lane_line(std::int64_t id, Vec2 from, Vec2 to, double spacing_m = 0.5) {
  Polyline line;
  line.id = id;
  line.type = RoadType::kLane;
  const int n = std::max(1, static_cast<int>(std::ceil((to - from).norm() / spacing_m)));
  for (int k = 0; k <= n; ++k) line.points_m.push_back(from + (static_cast<double>(k) / n) * (to - from));
  return line;
}

struct TestWorld {
  Scenario scenario;
  DynamicsConfig dynamics;
  std::vector<EnvState> history;

  explicit TestWorld(int num_steps = 91, int start_step = 10) {
    scenario.num_steps = num_steps;
    scenario.current_step = start_step;
    history.push_back(EnvState{});
    history.back().step = start_step;
  }

  // Adds an agent present now, whose log is the same pose and speed at every step.
  int add_agent(Vec2 p, double heading_rad, double speed_mps, double length_m = 4.5,
                double width_m = 2.0, AgentType type = AgentType::kVehicle) {
    Track t;
    t.id = static_cast<std::int64_t>(scenario.tracks.size());
    t.type = type;
    t.length_m = length_m;
    t.width_m = width_m;
    const Vec2 vel{speed_mps * std::cos(heading_rad), speed_mps * std::sin(heading_rad)};
    const auto n = static_cast<std::size_t>(scenario.num_steps);
    t.position_m.assign(n, p);
    t.velocity_mps.assign(n, vel);
    t.heading_rad.assign(n, heading_rad);
    t.valid.assign(n, 1);
    scenario.tracks.push_back(t);
    EnvState& now = history.back();
    now.agents.push_back(AgentState::from_pose(p, heading_rad, speed_mps));
    now.present.push_back(1);
    now.collided.push_back(0);
    now.offroad.push_back(0);
    return static_cast<int>(scenario.tracks.size()) - 1;
  }

  void set_lanes(std::vector<Polyline> lanes) { scenario.road_graph = RoadGraph(std::move(lanes)); }

  WorldView view() const { return WorldView{scenario, dynamics, history, scenario.current_step}; }
  const EnvState& now() const { return history.back(); }
  AgentState& state(int i) { return history.back().agents[static_cast<std::size_t>(i)]; }

  // Steps every present agent with actions[i] (clipped); agents without an action get zeros.
  void step(const std::vector<Action>& actions) {
    EnvState next = history.back();
    next.step += 1;
    for (std::size_t i = 0; i < next.agents.size(); ++i) {
      if (!next.present[i]) continue;
      Action a = i < actions.size() ? actions[i] : Action{};
      clip_action(a, dynamics);
      next.agents[i] = step_unicycle(history.back().agents[i], a, dynamics);
    }
    history.push_back(std::move(next));
  }
};

}  // namespace imapsim::testing
