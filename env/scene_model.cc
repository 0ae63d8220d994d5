#include "env/scene_model.h"

#include <algorithm>

#include "env/agent_assignment.h"
#include "env/collision/collision_checker.h"
#include "env/core/error.h"
#include "env/io/scenario_loader.h"
#include "env/sensors/range_sensor.h"

namespace imapsim {

std::shared_ptr<const SceneModel> SceneModel::compile(EnvConfig config, Scenario scenario) {
  if (scenario.ego_index < 0) choose_ego(scenario);
  const int start = config.start_step;
  if (start < 0 || start >= scenario.num_steps - 1)
    IMAPSIM_FAIL(scenario.source, ": start_step ", start, " is outside the log (", scenario.num_steps,
                 " steps; an episode needs at least one step after the start)");
  if (!scenario.ego().valid_at(start))
    IMAPSIM_FAIL(scenario.source, ": the ego (track ", scenario.ego().id, ") is not valid at start_step ", start);
  if (config.recenter) transform_scenario(scenario, ego_frame(scenario, start));
  // The constructor is private (a model exists only behind shared_ptr<const>), so no make_shared.
  return std::shared_ptr<const SceneModel>(new SceneModel(std::move(config), std::move(scenario)));
}

SceneModel::SceneModel(EnvConfig config, Scenario scenario)
    : config_(std::move(config)), scenario_(std::move(scenario)) {
  const Scenario& s = scenario_;
  const int n = num_tracks();
  const int start = config_.start_step;
  const AgentAssignment& rules = config_.agents;
  for (int i = 0; i < n; ++i) {
    if (!index_of_.emplace(s.tracks[i].id, i).second)
      IMAPSIM_FAIL(s.source, ": two tracks share the id ", s.tracks[i].id);
  }
  AgentAssignmentResult assigned = assign_agents(rules, s, start, config_.name);
  assignment_ = std::move(assigned.controllers);
  others_ = std::move(assigned.others);
  roles_.resize(n);
  replayed_.resize(n);
  for (int i = 0; i < n; ++i) {
    roles_[i] = assignment_[i].name;
    replayed_[i] = assignment_[i].name == kLogReplay;
  }

  road_edges_ = std::make_shared<const RoadEdgeGeometry>(s.road_graph);
  if (config_.observation.lidar_rays > 0) road_edge_rays_ = std::make_shared<const RoadEdgeRays>(s.road_graph);
  observer_ = std::make_unique<ObservationBuilder>(s, config_.observation);
  observation_space_ = imapsim::observation_space(config_.observation);
  action_space_ = imapsim::action_space(config_.dynamics);
  default_paths_ = &paths_from(start);
}

SceneModel::~SceneModel() = default;

int SceneModel::track_index(AgentId id) const {
  const auto it = index_of_.find(id);
  if (it == index_of_.end()) IMAPSIM_FAIL("unknown agent id ", id, " (scene ", scenario_.name, ")");
  return it->second;
}

std::optional<int> SceneModel::find_track(AgentId id) const {
  const auto it = index_of_.find(id);
  if (it == index_of_.end()) return std::nullopt;
  return it->second;
}

std::vector<AgentId> SceneModel::simulated_at(int step) const { return simulated_ids(scenario_, assignment_, step); }

const std::vector<LoggedPath>& SceneModel::paths_from(int start_step) const {
  // Every step asks for its episode's paths: the config's start step (almost every episode)
  // is answered without the lock; compile() built it, and map entries never move.
  if (default_paths_ != nullptr && start_step == config_.start_step) return *default_paths_;
  const std::lock_guard lock(paths_mutex_);
  auto it = paths_.find(start_step);
  if (it == paths_.end()) {
    std::vector<LoggedPath> paths;
    paths.reserve(scenario_.tracks.size());
    for (const Track& t : scenario_.tracks) paths.emplace_back(t, start_step);
    it = paths_.emplace(start_step, std::move(paths)).first;
  }
  return it->second;
}

std::shared_ptr<const SceneModel> load_scene_model(const EnvConfig& config) {
  return SceneModel::compile(config, load_scenario(config.scene));
}

}  // namespace imapsim
