#pragma once
// One environment as the Python package sees it: the Env, the YAML controllers of the agents
// Python does not drive (EpisodeRunner), and the set of agents Python drives.
//
// Python-driven ("controlled") agents:
//   kAll   every simulated agent at the start step (Env::possible_agents); the YAML controllers
//          of the simulated agents are not built.
//   kEgo   the ego only (simulated even when the YAML log-replays it); the other agents keep
//          their YAML controllers.
//   kIds   the listed track ids (each must be simulated at the start step).
// Controlled agents are assigned the controller name "python" (agents.overrides, or agents.ego),
// so drawings, legends and roles say who drives them. A controlled agent that the YAML's `rest`
// rule simulated thereby joins the metrics' "others" set, as any override does.
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "agents/episode_runner.h"
#include "env/env.h"
#include "render/render_options.h"

namespace imapsim::python {

enum class ControlMode { kAll, kEgo, kIds };

struct ControlSpec {
  ControlMode mode = ControlMode::kAll;
  std::vector<AgentId> ids;  // kIds only
};

// The compiled scene an env of `config` runs on once its controlled agents carry the role
// "python", and those agents' ids. Envs of equal configs can share one (BatchedEnvs does).
struct DrivenModel {
  std::shared_ptr<const SceneModel> model;
  std::vector<AgentId> controlled;  // ascending
};
// `scenario`: the loaded scene of config.scene, copied into the model (nullptr: read the file).
DrivenModel driven_model(EnvConfig config, const Scenario* scenario, const ControlSpec& control);

class DrivenEnv {
 public:
  DrivenEnv(EnvConfig config, const Scenario* scenario, const ControlSpec& control,
            std::optional<RenderOptions> render);
  DrivenEnv(const DrivenModel& model, std::optional<RenderOptions> render);
  ~DrivenEnv();

  // Controlled agents at the start step, ascending ids (the PettingZoo possible_agents).
  const std::vector<AgentId>& possible_agents() const { return possible_; }
  // Controlled agents still live.
  std::vector<AgentId> agents() const;
  int obs_dim() const { return env_->config().observation.size(); }

  // The results cover every simulated agent; the caller reads the controlled ones
  // (possible_agents()), so no per-step copy of the observations is made.
  // Seeding as Gymnasium does: a seed restarts the episode seed sequence; without one the next
  // episode seed is drawn from the sequence (the config's seed starts it on the first reset).
  ResetResult reset(std::optional<std::uint64_t> seed, const ResetOptions& options = {});
  std::uint64_t episode_seed() const { return env_->seed(); }
  // `actions`: one per live controlled agent. The reference stays valid until the next step.
  const StepResult& step(const AgentMap<Action>& actions);

  bool done() const { return env_->done(); }
  Env& env() { return *env_; }
  const Env& env() const { return *env_; }
  EpisodeRunner& runner() { return *runner_; }
  // The current frame with the controllers' overlays; Error when built without rendering.
  RgbImage render();

 private:
  std::unique_ptr<Env> env_;
  std::unique_ptr<EpisodeRunner> runner_;
  std::vector<AgentId> possible_;
  std::optional<std::mt19937_64> seeder_;
};

}  // namespace imapsim::python
