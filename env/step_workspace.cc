#include "env/step_workspace.h"

namespace imapsim {

StepWorkspace::StepWorkspace(const SceneModel& model) : checker(model.road_edges()) {
  const ObservationConfig& obs = model.config().observation;
  if (obs.lidar_rays > 0) {
    RangeSensorConfig config;
    config.num_rays = obs.lidar_rays;
    config.max_range_m = obs.lidar_range_m;
    lidar = std::make_unique<RangeSensor>(model.road_edge_rays(), config);
  }
}

}  // namespace imapsim
