#include "env/step.h"

#include <cmath>

#include "env/collision/collision_checker.h"
#include "env/core/error.h"
#include "env/scene_model.h"
#include "env/step_workspace.h"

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
  state.start_step = step;
  state.end_step = s.num_steps - 1;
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

void detect_collisions(const Scenario& s, CollisionChecker& checker, EnvState& state,
                       std::vector<OrientedBox>& boxes) {
  const std::size_t n = s.tracks.size();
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

const char* end_reason_name(EndReason reason) {
  switch (reason) {
    case EndReason::kNone: return "";
    case EndReason::kCollision: return "collision";
    case EndReason::kOffroad: return "offroad";
    case EndReason::kTimeLimit: return "time_limit";
    case EndReason::kLogEnd: return "log_end";
  }
  return "";
}

EnvState initial_state(const SceneModel& model, int start, double position_noise_m, std::mt19937_64& rng,
                       StepWorkspace& ws) {
  const Scenario& s = model.scenario();
  if (start < 0 || start >= s.num_steps - 1)
    IMAPSIM_FAIL(s.source, ": start_step ", start, " is outside the log (", s.num_steps, " steps)");
  if (!std::isfinite(position_noise_m) || position_noise_m < 0)
    IMAPSIM_FAIL("reset: initial_position_noise_m must be finite and >= 0, got ", position_noise_m);
  const std::vector<std::uint8_t>& replayed = model.replayed();
  const int n = model.num_tracks();

  EnvState st = log_state(s, start);
  st.end_step = std::min(start + model.config().episode_steps, s.num_steps - 1);
  st.live.assign(n, 0);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    if (replayed[i] || !st.present[i]) continue;
    st.live[i] = 1;
    if (position_noise_m > 0) {
      st.agents[i].x_m += position_noise_m * noise(rng);
      st.agents[i].y_m += position_noise_m * noise(rng);
    }
  }
  detect_collisions(s, ws.checker, st, ws.boxes);
  const std::vector<LoggedPath>& paths = model.paths_from(start);
  st.progress_m.assign(n, 0.0);
  st.path_hint.assign(n, 0);
  for (int i = 0; i < n; ++i)
    if (st.live[i]) st.progress_m[i] = paths[i].progress(st.agents[i].position(), st.path_hint[i]);
  return st;
}

StepOutcome evaluate_step(const SceneModel& model, const EnvState& state, std::span<const Action> actions,
                          StepWorkspace& ws) {
  const Scenario& s = model.scenario();
  const EnvConfig& config = model.config();
  const std::vector<std::uint8_t>& replayed = model.replayed();
  const int n = model.num_tracks();
  IMAPSIM_CHECK(static_cast<int>(actions.size()) == n && static_cast<int>(state.live.size()) == n,
                "evaluate_step: ", actions.size(), " actions and ", state.live.size(), " live flags for ", n,
                " tracks (start episodes with initial_state)");

  StepOutcome out;
  ws.applied.assign(n, Action{});
  out.clipped.assign(n, 0);
  for (int i = 0; i < n; ++i) {
    if (!state.live[i]) continue;
    ws.applied[i] = actions[i];
    out.clipped[i] = clip_action(ws.applied[i], config.dynamics);
  }

  EnvState& next = out.next;
  advance(s, replayed, state, ws.applied, config.dynamics, next);
  // Finished agents leave the world: everyone that is not live and not replayed.
  for (int i = 0; i < n; ++i)
    if (!replayed[i] && !state.live[i]) next.present[i] = 0;
  detect_collisions(s, ws.checker, next, ws.boxes);
  next.start_step = state.start_step;
  next.end_step = state.end_step;
  next.live = state.live;
  next.progress_m = state.progress_m;
  next.path_hint = state.path_hint;
  out.time_up = next.step >= next.end_step;
  const bool log_end = out.time_up && next.end_step == s.num_steps - 1 &&
                       next.end_step < state.start_step + config.episode_steps;

  const std::vector<LoggedPath>& paths = model.paths_from(state.start_step);
  const RewardConfig& w = config.rewards;
  out.rewards.assign(n, 0.0);
  out.end_reasons.assign(n, EndReason::kNone);
  for (int i = 0; i < n; ++i) {
    if (!state.live[i]) continue;
    const Track& t = s.tracks[i];
    const AgentState& a = next.agents[i];
    const Action& u = ws.applied[i];
    const double progress = paths[i].progress(a.position(), next.path_hint[i]);
    double reward = w.progress * (progress - state.progress_m[i]);
    next.progress_m[i] = progress;
    reward += w.collision * next.collided[i] + w.offroad * next.offroad[i];
    reward += w.action_l2 * (u.accel_mps2 * u.accel_mps2 + u.yaw_rate_radps * u.yaw_rate_radps);
    if (w.log_divergence != 0 && t.valid_at(next.step)) reward += w.log_divergence * (a.position() - t.position_m[next.step]).norm();
    out.rewards[i] = reward;

    const bool collided = next.collided[i], offroad = next.offroad[i];
    const bool term = (config.termination.on_collision && collided) || (config.termination.on_offroad && offroad);
    EndReason& reason = out.end_reasons[i];
    if (term) reason = collided && config.termination.on_collision ? EndReason::kCollision : EndReason::kOffroad;
    else if (out.time_up) reason = log_end ? EndReason::kLogEnd : EndReason::kTimeLimit;
    if (reason != EndReason::kNone) next.live[i] = 0;
  }
  return out;
}

}  // namespace imapsim
