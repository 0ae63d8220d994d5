#include "python/src/driven_env.h"

#include <algorithm>

#include "env/agent_assignment.h"
#include "env/core/error.h"
#include "env/io/scenario_loader.h"
#include "render/osmesa_renderer.h"

namespace imapsim::python {

namespace {

inline constexpr const char* kPython = "python";

}  // namespace

DrivenModel driven_model(EnvConfig config, const Scenario* scenario, const ControlSpec& control) {
  std::optional<Scenario> loaded;
  if (!scenario) scenario = &loaded.emplace(load_scenario(config.scene));
  if (control.mode == ControlMode::kEgo && config.agents.ego.name == kLogReplay)
    config.agents.ego = ControllerSpec{kPython, {}, {}};
  // The YAML's assignment decides which agents are simulated: read off before the one compile.
  std::optional<Scenario> with_ego;
  if (scenario->ego_index < 0) {
    choose_ego(with_ego.emplace(*scenario));
    scenario = &*with_ego;
  }
  const int start = config.start_step;
  if (start < 0 || start >= scenario->num_steps - 1)  // compile() says why; its message names the scene
    return DrivenModel{SceneModel::compile(config, *scenario), {}};
  const AgentAssignmentResult assigned = assign_agents(config.agents, *scenario, start, config.name);
  const std::vector<AgentId> simulated = simulated_ids(*scenario, assigned.controllers, start);
  const AgentId ego = scenario->ego().id;
  DrivenModel out;
  switch (control.mode) {
    case ControlMode::kAll:
      out.controlled = simulated;
      break;
    case ControlMode::kEgo:
      if (!std::binary_search(simulated.begin(), simulated.end(), ego))
        IMAPSIM_FAIL(config.name, ": the ego (agent ", ego, ") is not present at the start step ", config.start_step);
      out.controlled = {ego};
      break;
    case ControlMode::kIds:
      for (AgentId id : control.ids) {
        const auto track = std::find_if(scenario->tracks.begin(), scenario->tracks.end(),
                                        [&](const Track& t) { return t.id == id; });
        if (track == scenario->tracks.end())
          IMAPSIM_FAIL("unknown agent id ", id, " (scene ", scenario->name, ")");
        if (!std::binary_search(simulated.begin(), simulated.end(), id))
          IMAPSIM_FAIL(config.name, ": agent ", id, " is not simulated at the start step (controller '",
                       assigned.controllers[track - scenario->tracks.begin()].name,
                       "'); assign it a controller other than log_replay in the scenario");
        out.controlled.push_back(id);
      }
      std::sort(out.controlled.begin(), out.controlled.end());
      out.controlled.erase(std::unique(out.controlled.begin(), out.controlled.end()), out.controlled.end());
      break;
  }
  // Python-driven agents get the role "python" (drawn and listed as such, no YAML controller).
  for (AgentId id : out.controlled) {
    if (id == ego)
      config.agents.ego = ControllerSpec{kPython, {}, {}};
    else
      config.agents.overrides[id] = ControllerSpec{kPython, {}, {}};
  }
  out.model = SceneModel::compile(std::move(config), *scenario);
  return out;
}

DrivenEnv::DrivenEnv(EnvConfig config, const Scenario* scenario, const ControlSpec& control,
                     std::optional<RenderOptions> render)
    : DrivenEnv(driven_model(std::move(config), scenario, control), std::move(render)) {}

DrivenEnv::DrivenEnv(const DrivenModel& model, std::optional<RenderOptions> render)
    : possible_(model.controlled) {
  env_ = std::make_unique<Env>(model.model);
  std::vector<int> external;
  for (AgentId id : possible_) external.push_back(env_->track_index(id));
  runner_ = std::make_unique<EpisodeRunner>(*env_, external);
  if (render) env_->set_renderer(std::make_unique<OsmesaRenderer>(*render));
}

DrivenEnv::~DrivenEnv() = default;

std::vector<AgentId> DrivenEnv::agents() const {
  std::vector<AgentId> live;
  for (AgentId id : env_->agents())
    if (std::binary_search(possible_.begin(), possible_.end(), id)) live.push_back(id);
  return live;
}

ResetResult DrivenEnv::reset(std::optional<std::uint64_t> seed, const ResetOptions& options) {
  std::uint64_t episode_seed = 0;
  if (seed) {
    seeder_.emplace(*seed);
    episode_seed = *seed;
  } else if (!seeder_) {
    seeder_.emplace(env_->config().seed);
    episode_seed = env_->config().seed;
  } else {
    episode_seed = (*seeder_)();
  }
  return runner_->reset(episode_seed, options);
}

const StepResult& DrivenEnv::step(const AgentMap<Action>& actions) {
  if (!env_->was_reset()) IMAPSIM_FAIL("step() before reset()");
  if (env_->done()) IMAPSIM_FAIL("step() after the episode ended; call reset()");
  runner_->step(actions);
  return runner_->last_step();
}

RgbImage DrivenEnv::render() { return env_->render(runner_->overlays()); }

}  // namespace imapsim::python
