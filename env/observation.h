#pragma once
// Per-agent vector observation in the agent's own frame (x forward, y left), float32.
//
// Layout (offsets in floats), sizes fixed by ObservationConfig:
//   [0, kSelfFeatures)                     self: speed, length, width, type one-hot(4)
//   then max_agents x kAgentFeatures       nearest other agents within agent_radius_m, nearest
//                                          first: dx, dy, cos dphi, sin dphi, vx, vy, length,
//                                          width, type one-hot(4), present flag
//   then max_road_points x kRoadFeatures   road-graph points within road_radius_m (the nearest
//                                          ones when there are more), by 5 m grid cell
//                                          (nearest cells first), then along their polyline:
//                                          dx, dy, ux, uy (unit direction to the next point),
//                                          type one-hot(7), flag
//   then lidar_rays                        ray-cast ranges in metres (optional)
// Missing entries are all zero (flag 0). Values are clamped into the declared Box bounds.
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "env/env_state.h"
#include "env/observation_kernels.h"
#include "env/scenario.h"

namespace imapsim {

inline constexpr int kSelfFeatures = 3 + kNumAgentTypes;
inline constexpr int kAgentFeatures = 8 + kNumAgentTypes + 1;
inline constexpr int kRoadFeatures = 4 + kNumRoadTypes + 1;
static_assert(kSelfFeatures == 7 && kAgentFeatures == 13 && kRoadFeatures == 12);

struct ObservationConfig {
  int max_agents = 16;
  double agent_radius_m = 80.0;
  int max_road_points = 1000;
  double road_radius_m = 80.0;
  int lidar_rays = 0;          // 0: no range sensor
  double lidar_range_m = 50.0;
  int size() const {
    return kSelfFeatures + max_agents * kAgentFeatures + max_road_points * kRoadFeatures + lidar_rays;
  }
  friend bool operator==(const ObservationConfig&, const ObservationConfig&) = default;
};

// A Gymnasium-style Box space of float32.
struct BoxSpace {
  std::vector<int> shape;
  std::vector<float> low;
  std::vector<float> high;
  const char* dtype = "float32";
  bool contains(std::span<const float> x) const;
};

BoxSpace observation_space(const ObservationConfig& config);
BoxSpace action_space(const DynamicsConfig& dynamics);  // [accel, yaw rate]

// Scratch space of ObservationBuilder::build, owned by the caller (one per thread) so that the
// hot path allocates nothing and the builder stays immutable and shareable.
// It also remembers, per track, how far the agent's nearest road points reached at its last
// observation: a bound for the next query that changes its cost, never its result.
struct ObservationScratch {
  struct RoadReach {
    Vec2 from;
    double distance_m = -1;  // < 0: none yet
  };
  std::vector<std::pair<double, int>> near;  // (squared distance, agent index)
  std::vector<std::uint64_t> road_points;
  std::vector<RoadReach> road_reach;         // by track index
};

// Builds observations for one scene. Holds a grid index of road points built once; build() is
// const and may run on several threads at once, each with its own scratch.
class ObservationBuilder {
 public:
  ObservationBuilder(const Scenario& scenario, const ObservationConfig& config);
  ~ObservationBuilder();
  ObservationBuilder(ObservationBuilder&&) noexcept;
  ObservationBuilder& operator=(ObservationBuilder&&) noexcept;

  const ObservationConfig& config() const { return config_; }
  // Writes agent `index`'s observation; out.size() == config.size(). `ranges` holds
  // config.lidar_rays values (empty when lidar is off).
  void build(const EnvState& state, int index, std::span<const float> ranges, std::span<float> out,
             ObservationScratch& scratch) const;

  // Which version of the road loops runs (observation_kernels.h): default_isa() unless
  // set. Every version gives bit-identical observations; tests and benchmarks switch to compare.
  observation_kernels::Isa kernels() const;
  void set_kernels(observation_kernels::Isa isa);

 private:
  struct RoadIndex;
  const Scenario* scenario_;
  ObservationConfig config_;
  std::unique_ptr<RoadIndex> roads_;
};

}  // namespace imapsim
