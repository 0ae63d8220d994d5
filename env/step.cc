#include "env/step.h"

#include "env/collision/collision_checker.h"
#include "env/core/error.h"

namespace imapsim {

AgentState logged_agent_state(const Scenario& s, int index, int step) {
  const Track& t = s.tracks[index];
  IMAPSIM_CHECK(t.valid_at(step), "track ", t.id, " not valid at step ", step);
  return AgentState::from_pose(t.position_m[step], t.heading_rad[step], t.velocity_mps[step].norm());
}

EnvState log_state(const Scenario& s, int step) {
  const std::size_t n = s.tracks.size();
  EnvState state;
  state.step = step;
  state.agents.resize(n);
  state.present.assign(n, 0);
  state.collided.assign(n, 0);
  state.offroad.assign(n, 0);
  state.actions.assign(n, Action{});
  for (std::size_t i = 0; i < n; ++i) {
    if (!s.tracks[i].valid_at(step)) continue;
    state.present[i] = 1;
    state.agents[i] = logged_agent_state(s, static_cast<int>(i), step);
  }
  return state;
}

OrientedBox agent_box(const Scenario& s, int index, const AgentState& a) {
  const Track& t = s.tracks[index];
  return {a.position(), a.cos_heading, a.sin_heading, t.length_m, t.width_m};
}

void advance(const Scenario& s, std::span<const std::uint8_t> replayed, const EnvState& prev,
             std::span<const Action> actions, const DynamicsConfig& dynamics, EnvState& next) {
  const std::size_t n = s.tracks.size();
  IMAPSIM_CHECK(replayed.size() == n && actions.size() == n && prev.agents.size() == n,
                "advance: sizes differ from the track count");
  IMAPSIM_CHECK(&prev != &next, "advance: next aliases prev");
  const int step = prev.step + 1;
  next.step = step;
  next.agents.resize(n);
  next.present.resize(n);
  next.collided.assign(n, 0);
  next.offroad.assign(n, 0);
  next.collision_pairs.clear();
  next.actions.assign(actions.begin(), actions.end());
  for (std::size_t i = 0; i < n; ++i) {
    if (replayed[i]) {
      const bool valid = s.tracks[i].valid_at(step);
      next.present[i] = valid;
      next.agents[i] = valid ? logged_agent_state(s, static_cast<int>(i), step) : prev.agents[i];
      next.actions[i] = Action{};
    } else {
      next.present[i] = prev.present[i];
      next.agents[i] = prev.present[i] ? step_unicycle(prev.agents[i], actions[i], dynamics) : prev.agents[i];
    }
  }
}

void detect_collisions(const Scenario& s, CollisionChecker& checker, EnvState& state) {
  const std::size_t n = s.tracks.size();
  thread_local std::vector<OrientedBox> boxes;
  boxes.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    if (state.present[i]) boxes[i] = agent_box(s, static_cast<int>(i), state.agents[i]);
  checker.update(boxes, state.present);
  state.collision_pairs = checker.overlapping_pairs();
  state.collided.assign(n, 0);
  for (const auto& [a, b] : state.collision_pairs) state.collided[a] = state.collided[b] = 1;
  state.offroad.assign(n, 0);
  checker.offroad(state.offroad);
}

}  // namespace imapsim
