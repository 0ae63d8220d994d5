#pragma once
// Env: the stateful, Gymnasium/PettingZoo-parallel style wrapper around the pure step.
//
// Semantics (DESIGN.md section 8):
// - Agents are addressed by track id. possible_agents() = the simulated agents (controller other
//   than log_replay) present at the start step; agents() = those still live.
// - reset(seed) returns observations and infos for all live agents. step(actions) needs exactly
//   one action per live agent (unknown or missing ids and non-finite actions are errors naming
//   the agent) and returns five per-agent maps whose keys are exactly the agents live before the
//   step. An agent that terminated or was truncated is removed and never comes back.
// - Log-replay agents are background objects placed on their logged states; they are not API
//   agents and never take actions.
// - Out-of-range actions are clipped to the dynamics bounds and reported in the info.
// - step() or render() before reset() is an error; close() twice is harmless.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "env/env_config.h"
#include "env/draw/frame_renderer.h"
#include "env/env_state.h"
#include "env/metrics.h"
#include "env/observation.h"
#include "env/scenario.h"
#include "env/scene_model.h"
#include "env/world_view.h"

namespace imapsim {

struct StepWorkspace;

template <typename T>
using AgentMap = std::map<AgentId, T>;  // ordered: iteration order is deterministic
using Observation = std::vector<float>;

struct AgentInfo {
  int step = 0;                     // log step of the returned state
  bool action_clipped = false;
  Action applied_action;            // after clipping
  bool collided = false;
  bool offroad = false;
  std::vector<AgentId> collided_with;
  std::string end_reason;           // "", "collision", "offroad", "time_limit", "log_end"
  // Numbers reported by whatever drives the agent (Env leaves it empty; EpisodeRunner copies
  // a controller's Controller::stats here, e.g. a planner's "plan_time_s").
  std::map<std::string, double> extra;
};

struct ResetResult {
  AgentMap<Observation> observations;
  AgentMap<AgentInfo> infos;
};

struct StepResult {
  AgentMap<Observation> observations;
  AgentMap<double> rewards;
  AgentMap<bool> terminated;
  AgentMap<bool> truncated;
  AgentMap<AgentInfo> infos;
};

struct ResetOptions {
  std::optional<int> start_step;        // override the config's start step
  double initial_position_noise_m = 0;  // Gaussian noise on simulated agents' start positions
};

// An episode of a SceneModel: the immutable compiled scene (shared with any other Env on it), the
// history of EnvStates, this env's StepWorkspace and random engine. step() is the pure
// evaluate_step (env/step.h) plus the API's checks and per-agent maps. The constructors do no
// file I/O: load_scene_model(config) reads a scene file.
class Env {
 public:
  explicit Env(std::shared_ptr<const SceneModel> model);
  // Compiles an already loaded scene (config.scene is only a label then).
  Env(EnvConfig config, Scenario scenario);
  ~Env();
  Env(Env&&) noexcept;
  Env& operator=(Env&&) noexcept;

  ResetResult reset(std::optional<std::uint64_t> seed = std::nullopt, const ResetOptions& options = {});
  StepResult step(const AgentMap<Action>& actions);
  // The same, written into `out`: entries of agents that are no longer live are removed, the
  // others overwritten in place, so a loop that keeps one StepResult reuses its observation
  // buffers instead of allocating and zeroing them every step (48 KB per agent by default).
  void step(const AgentMap<Action>& actions, StepResult& out);
  void close();

  const std::vector<AgentId>& agents() const { return agents_; }
  // Simulated agents present at the start step (known before reset; reset with another
  // start_step recomputes them).
  const std::vector<AgentId>& possible_agents() const { return possible_agents_; }
  // The same object for every agent and every call.
  const BoxSpace& observation_space(AgentId id) const;
  const BoxSpace& action_space(AgentId id) const;
  // No live agent is left (when there were some), or the time limit / log end was reached.
  bool done() const;
  bool was_reset() const { return !history_.empty(); }

  const std::shared_ptr<const SceneModel>& model() const { return model_; }
  const EnvConfig& config() const { return model_->config(); }
  const Scenario& scenario() const { return model_->scenario(); }  // in the episode frame
  const EnvState& state() const;
  std::span<const EnvState> history() const { return history_; }
  WorldView view() const;
  // Track index of an agent id; Error naming the id when the scene has no such agent.
  int track_index(AgentId id) const;
  // Controller assigned to each track by the config (kLogReplay for background agents).
  const std::vector<ControllerSpec>& assignment() const { return model_->assignment(); }
  const std::vector<std::uint8_t>& replayed() const { return model_->replayed(); }
  // Indices of the "others" evaluation set (assigned by the agents.others rule or overrides).
  const std::vector<int>& others() const { return model_->others(); }
  int ego_index() const { return model_->ego_index(); }
  // The episode's random engine (seeded by reset); controllers draw their seeds from it.
  std::mt19937_64& rng() { return rng_; }
  std::uint64_t seed() const { return seed_; }

  EpisodeMetrics metrics() const;

  // Rendering (Gymnasium's render_mode "rgb_array" at the simulation rate). env/ draws through
  // the FrameRenderer interface; the caller supplies one (render/OsmesaRenderer).
  static constexpr const char* kRenderMode = "rgb_array";
  double render_fps() const { return 1.0 / model_->scenario().dt_s; }
  void set_renderer(std::unique_ptr<FrameRenderer> renderer);
  // The current state as a drawing (roles = controller names), episode time in seconds.
  SceneDrawing drawing() const;
  // H x W x 3 uint8 frame of the current state; Error before reset or without a renderer.
  RgbImage render();
  // The same frame with trajectory overlays (plans, predictions, CEM samples) drawn on top.
  RgbImage render(std::span<const TrajectoryOverlay> overlays);

 private:
  void observe(AgentId id, Observation& out);
  double ego_nearest_distance() const;
  void update_lidar();

  std::shared_ptr<const SceneModel> model_;
  std::unique_ptr<StepWorkspace> workspace_;
  std::unique_ptr<FrameRenderer> renderer_;
  std::vector<AgentId> possible_agents_, agents_;
  std::vector<EnvState> history_;
  std::vector<double> ego_nearest_m_;
  std::mt19937_64 rng_;
  std::uint64_t seed_ = 0;
  bool closed_ = false;
};

}  // namespace imapsim
