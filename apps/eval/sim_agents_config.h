#pragma once
// The Waymo Open Sim Agents Challenge (WOSAC) 2025 scoring configuration, written out in code:
// for each feature, its estimator (histogram range, bins and pseudocount, or Bernoulli), whether
// time steps are pooled into one distribution per object, its meta-metric weight and its bucket.
// The numbers are those of waymo-open-dataset's challenge_2025_sim_agents_config.textproto.
#include <array>
#include <string_view>

namespace imapsim::apps::eval::sim_agents {

enum class Feature : int {
  kLinearSpeed = 0, kLinearAcceleration, kAngularSpeed, kAngularAcceleration,
  kDistanceToNearestObject, kCollision, kTimeToCollision,
  kDistanceToRoadEdge, kOffroad, kTrafficLightViolation,
};
inline constexpr int kNumFeatures = 10;

enum class Bucket : int { kKinematic = 0, kInteractive, kMap };
inline constexpr int kNumBuckets = 3;

struct FeatureConfig {
  std::string_view name;       // WOSAC's field name
  Bucket bucket;
  bool bernoulli;              // boolean per object (any step), else a histogram over steps
  double min_val, max_val;     // histogram range (values outside are clipped into it)
  int num_bins;
  double pseudocount;          // added to every bin before normalising
  double weight;               // meta-metric weight
};

// Bernoulli features use WOSAC's default pseudocount (sim_agents_metrics.proto: 0.001).
inline constexpr std::array<FeatureConfig, kNumFeatures> kWosac2025 = {{
    {"linear_speed", Bucket::kKinematic, false, 0.0, 25.0, 10, 0.1, 0.05},
    {"linear_acceleration", Bucket::kKinematic, false, -12.0, 12.0, 11, 0.1, 0.05},
    {"angular_speed", Bucket::kKinematic, false, -0.628, 0.628, 11, 0.1, 0.05},
    {"angular_acceleration", Bucket::kKinematic, false, -3.14, 3.14, 11, 0.1, 0.05},
    {"distance_to_nearest_object", Bucket::kInteractive, false, -5.0, 40.0, 10, 0.1, 0.10},
    {"collision_indication", Bucket::kInteractive, true, 0, 0, 2, 0.001, 0.25},
    {"time_to_collision", Bucket::kInteractive, false, 0.0, 5.0, 10, 0.1, 0.10},
    {"distance_to_road_edge", Bucket::kMap, false, -20.0, 40.0, 10, 0.1, 0.05},
    {"offroad_indication", Bucket::kMap, true, 0, 0, 2, 0.001, 0.25},
    {"traffic_light_violation", Bucket::kMap, true, 0, 0, 2, 0.001, 0.05},
}};

inline const FeatureConfig& config_of(Feature f) { return kWosac2025[static_cast<int>(f)]; }

inline constexpr std::array<std::string_view, kNumBuckets> kBucketNames = {"kinematic", "interactive", "map_based"};

// Interaction constants of WOSAC's interaction_features.py.
inline constexpr double kMaxTimeToCollisionS = 5.0;
inline constexpr double kFollowMaxHeadingDiffRad = 75.0 * 3.14159265358979323846 / 180.0;
inline constexpr double kFollowSmallOverlapHeadingDiffRad = 10.0 * 3.14159265358979323846 / 180.0;
inline constexpr double kFollowSmallOverlapM = 0.5;
// Stand-in for "no such object" distances (WOSAC's EXTREMELY_LARGE_DISTANCE); histograms clip it.
inline constexpr double kFarDistanceM = 1e10;

}  // namespace imapsim::apps::eval::sim_agents
