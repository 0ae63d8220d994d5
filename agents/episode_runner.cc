#include "agents/episode_runner.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>

#include "agents/registry.h"
#include "env/core/error.h"

namespace imapsim {

ControllerParams to_controller_params(const ControllerSpec& spec) {
  ControllerParams params;
  params.base_dir = spec.base_dir;
  // Types come from the YAML (ParamValue); booleans are the options "true"/"false" that
  // ControllerParams::get_bool reads.
  for (const auto& [key, value] : spec.params) {
    if (value.is_number())
      params.set(key, value.number());
    else
      params.set_option(key, value.to_string());
  }
  return params;
}

EpisodeRunner::EpisodeRunner(Env& env, std::vector<int> external) : env_(env), external_(std::move(external)) {
  const auto& assignment = env.assignment();
  std::sort(external_.begin(), external_.end());
  external_.erase(std::unique(external_.begin(), external_.end()), external_.end());
  for (int i : external_) {
    IMAPSIM_CHECK(i >= 0 && i < static_cast<int>(assignment.size()), "external track index ", i);
    if (env.replayed()[i])
      IMAPSIM_FAIL(env.config().name, ": agent ", env.scenario().tracks[i].id,
                   " is log-replayed and cannot be driven from outside");
  }
  std::map<std::string, int> group_of;  // key: name + params, so equal specs share a controller
  const int ego = env.ego_index();
  for (int i = 0; i < static_cast<int>(assignment.size()); ++i) {
    const ControllerSpec& spec = assignment[i];
    if (env.replayed()[i] || std::binary_search(external_.begin(), external_.end(), i)) continue;
    std::string key = spec.name;
    for (const auto& [k, v] : spec.params) key += "|" + k + (v.is_string() ? "='" : "=") + v.to_string();
    if (i == ego) key = "<ego>" + key;  // the ego's controller (a planner later) is its own
    auto [it, inserted] = group_of.emplace(key, static_cast<int>(groups_.size()));
    if (inserted) {
      Group g;
      try {
        g.controller = make_controller(spec.name, to_controller_params(spec));
      } catch (const Error& e) {
        IMAPSIM_FAIL(env.config().name, ": agent ", env.scenario().tracks[i].id, ": ", e.what());
      }
      groups_.push_back(std::move(g));
    }
    groups_[it->second].agents.push_back(i);
  }
}

EpisodeRunner::~EpisodeRunner() = default;

ResetResult EpisodeRunner::reset(std::uint64_t seed, const ResetOptions& options) {
  ResetResult result = env_.reset(seed, options);
  returns_.clear();
  last_ = StepResult{};
  const WorldView view = env_.view();
  const EnvState& now = view.now();
  for (auto& g : groups_) {
    std::vector<int> live;
    for (int i : g.agents)
      if (now.present[i]) live.push_back(i);
    g.agents = live;
    g.controller->reset(view, g.agents, env_.rng()());
  }
  return result;
}

bool EpisodeRunner::step(const AgentMap<Action>& external_actions) {
  if (env_.done()) return false;
  const WorldView view = env_.view();
  const EnvState& now = view.now();
  AgentMap<Action> actions;
  for (const auto& [id, action] : external_actions) {
    const int i = env_.track_index(id);  // Error naming an unknown id
    if (!std::binary_search(external_.begin(), external_.end(), i))
      IMAPSIM_FAIL("step: agent ", id, " is driven by its controller '", roles()[i], "', not from outside");
    actions[id] = action;  // Env::step checks liveness and finiteness, naming the agent
  }
  // Env::step checks the actions too, but only after the controllers below have acted (and
  // advanced their recurrent state): a caller's mistake is caught here first, so that after the
  // error the episode continues exactly as if the bad call had not been made.
  for (int i : external_) {
    const AgentId id = env_.scenario().tracks[i].id;
    if (now.present[i] && std::binary_search(env_.agents().begin(), env_.agents().end(), id) && !actions.count(id))
      IMAPSIM_FAIL("step: no action for agent ", id);
  }
  AgentMap<std::map<std::string, double>> stats;
  std::vector<int> live;
  std::vector<Action> out;
  std::map<std::string, double> group_stats;
  for (auto& g : groups_) {
    live.clear();
    for (int i : g.agents)
      if (now.present[i] && std::binary_search(env_.agents().begin(), env_.agents().end(), env_.scenario().tracks[i].id))
        live.push_back(i);
    if (live.empty()) continue;
    out.assign(live.size(), Action{});
    g.controller->act(view, live, out);
    group_stats.clear();
    g.controller->stats(group_stats);
    for (std::size_t k = 0; k < live.size(); ++k) {
      const AgentId id = env_.scenario().tracks[live[k]].id;
      actions[id] = out[k];
      if (!group_stats.empty()) stats[id] = group_stats;
    }
  }
  env_.step(actions, last_);  // reuses last_'s observation buffers
  for (auto& [id, s] : stats)
    if (auto it = last_.infos.find(id); it != last_.infos.end()) it->second.extra = std::move(s);
  for (const auto& [id, reward] : last_.rewards) returns_[id] += reward;
  return true;
}

const Controller* EpisodeRunner::controller_of(int index) const {
  for (const auto& g : groups_)
    if (std::find(g.agents.begin(), g.agents.end(), index) != g.agents.end()) return g.controller.get();
  return nullptr;
}

std::vector<TrajectoryOverlay> EpisodeRunner::overlays() const {
  std::vector<TrajectoryOverlay> out;
  for (const auto& g : groups_) g.controller->overlays(out);
  return out;
}

EpisodeResult EpisodeRunner::run(std::uint64_t seed, int max_steps, const std::function<void(Env&)>& on_step) {
  const auto t0 = std::chrono::steady_clock::now();
  reset(seed);
  if (on_step) on_step(env_);
  for (int k = 0; (max_steps < 0 || k < max_steps) && step(); ++k)
    if (on_step) on_step(env_);
  EpisodeResult result;
  result.metrics = env_.metrics();
  result.returns = returns_;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace imapsim
