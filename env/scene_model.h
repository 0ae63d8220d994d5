#pragma once
// SceneModel: the immutable, shareable compiled scene, as MuJoCo's mjModel is to mjData. It holds
// the Scenario in the episode frame and everything derived from it that never changes during an
// episode: the agent assignment, the FCL road-edge geometry, the range sensor's road edges, the
// observation road index, the logged reference paths and the spaces. Environments hold it through shared_ptr<const>, so N
// environments on one scene compile it once; what changes per episode lives in EnvState and
// the per-environment StepWorkspace (env/step_workspace.h).
//
// Every const member may be called from several threads at once (paths_from memoises under a
// mutex). compile() does no file I/O; load_scene_model() is the loader that reads the scene.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "env/env_config.h"
#include "env/metrics.h"
#include "env/observation.h"
#include "env/scenario.h"

namespace imapsim {

class RoadEdgeGeometry;
class RoadEdgeRays;

using AgentId = std::int64_t;

class SceneModel {
 public:
  // Chooses the ego when the scenario names none, checks that start_step lies inside the log
  // with the ego valid there, re-centres the scene on the ego when config.recenter, and builds
  // the derived structures. Errors name the scene, the field and the agent.
  static std::shared_ptr<const SceneModel> compile(EnvConfig config, Scenario scenario);

  SceneModel(const SceneModel&) = delete;
  SceneModel& operator=(const SceneModel&) = delete;
  ~SceneModel();

  const EnvConfig& config() const { return config_; }
  const Scenario& scenario() const { return scenario_; }  // in the episode frame
  int num_tracks() const { return static_cast<int>(scenario_.tracks.size()); }
  int ego_index() const { return scenario_.ego_index; }

  // Controller assigned to each track by the config (kLogReplay for background agents).
  const std::vector<ControllerSpec>& assignment() const { return assignment_; }
  const std::vector<std::uint8_t>& replayed() const { return replayed_; }
  // Controller name per track, for drawings.
  const std::vector<std::string>& roles() const { return roles_; }
  // Indices of the "others" evaluation set (the agents.others rule and overrides).
  const std::vector<int>& others() const { return others_; }
  // Track index of an agent id; Error naming the id and scene when there is none.
  int track_index(AgentId id) const;
  std::optional<int> find_track(AgentId id) const;
  // Simulated (not log-replayed) agents valid at `step`, by ascending id.
  std::vector<AgentId> simulated_at(int step) const;

  const ObservationBuilder& observer() const { return *observer_; }
  const std::shared_ptr<const RoadEdgeGeometry>& road_edges() const { return road_edges_; }
  // The range sensor's road edges (Box2D); null when the observation has no rays.
  const std::shared_ptr<const RoadEdgeRays>& road_edge_rays() const { return road_edge_rays_; }
  const BoxSpace& observation_space() const { return observation_space_; }
  const BoxSpace& action_space() const { return action_space_; }

  // Every track's logged path from `start_step` on (the progress reward's reference), built
  // once per start step and kept; the config's start step is built by compile().
  const std::vector<LoggedPath>& paths_from(int start_step) const;

 private:
  SceneModel(EnvConfig config, Scenario scenario);

  EnvConfig config_;
  Scenario scenario_;
  std::vector<ControllerSpec> assignment_;
  std::vector<std::uint8_t> replayed_;
  std::vector<std::string> roles_;
  std::vector<int> others_;
  std::map<AgentId, int> index_of_;
  std::unique_ptr<ObservationBuilder> observer_;
  std::shared_ptr<const RoadEdgeGeometry> road_edges_;
  std::shared_ptr<const RoadEdgeRays> road_edge_rays_;
  BoxSpace observation_space_, action_space_;
  mutable std::mutex paths_mutex_;
  mutable std::map<int, std::vector<LoggedPath>> paths_;  // by start step; entries never move
  const std::vector<LoggedPath>* default_paths_ = nullptr;  // paths_[config_.start_step]
};

// Loads config.scene (one scene: a TFRecord needs FILE:INDEX or FILE@ID) and compiles it.
std::shared_ptr<const SceneModel> load_scene_model(const EnvConfig& config);

}  // namespace imapsim
