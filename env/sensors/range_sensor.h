#pragma once
// Lidar-like range sensor: rays from an agent's pose against road edges and other agents'
// boxes, cast with Box2D (kept inside range_sensor.cc).
//
// Ray layout: ray k points at heading + angle_k with
//   full circle (fov_rad >= 2 pi): angle_k = k * 2 pi / num_rays            (ray 0 straight ahead)
//   otherwise:                     angle_k = -fov/2 + k * fov / (num_rays - 1) (0 when num_rays == 1)
// so rays run counter-clockwise. Each ray reports the distance to the first thing it meets, or
// max_range_m when it meets nothing within range. Road edges are two-sided segments; agent
// boxes are their oriented footprints. A ray that starts inside a box does not see that box
// (Box2D convention), and the observing agent's own box is always skipped. Box2D computes in
// single precision: ranges are exact to about 1e-5 m relative at scene scale (scenes are
// centred on the ego).
#include <cstdint>
#include <memory>
#include <span>

#include "env/core/geometry.h"
#include "env/env_state.h"
#include "env/road_graph.h"

namespace imapsim {

struct RangeSensorConfig {
  int num_rays = 64;
  double fov_rad = 2.0 * 3.14159265358979323846;  // >= 2 pi means the full circle
  double max_range_m = 50.0;
  bool see_road_edges = true;
  bool see_agents = true;
};

// What one ray hit.
struct RayHit {
  enum class Kind : std::uint8_t { kNothing = 0, kRoadEdge, kAgent };
  Kind kind = Kind::kNothing;
  int index = -1;  // polyline index in the RoadGraph (kRoadEdge) or agent index (kAgent)
};

// The static road-edge shapes of one scene (a Box2D world of two-sided edges), built once from
// the graph's kRoadEdge polylines (the graph is not referenced afterwards). Immutable: any
// number of sensors, on any threads, cast rays against it at once.
class RoadEdgeRays {
 public:
  explicit RoadEdgeRays(const RoadGraph& roads);
  ~RoadEdgeRays();
  RoadEdgeRays(const RoadEdgeRays&) = delete;
  RoadEdgeRays& operator=(const RoadEdgeRays&) = delete;

 private:
  friend class RangeSensor;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One sensor per episode (or thread): shared road edges plus its own agent boxes. scan() only
// reads (Box2D's world ray cast keeps its traversal stack per call); update() must not run while
// another thread scans this sensor.
class RangeSensor {
 public:
  // Throws Error for a config with num_rays < 1, fov_rad <= 0 or max_range_m <= 0 (non-finite
  // included), naming the field and value. `roads` may be null when config.see_road_edges is off.
  RangeSensor(std::shared_ptr<const RoadEdgeRays> roads, const RangeSensorConfig& config);
  // Builds its own RoadEdgeRays from the graph (when it sees road edges).
  RangeSensor(const RoadGraph& roads, const RangeSensorConfig& config);
  ~RangeSensor();
  RangeSensor(RangeSensor&&) noexcept;
  RangeSensor& operator=(RangeSensor&&) noexcept;

  const RangeSensorConfig& config() const { return config_; }

  // Sets this step's agent boxes (index = agent index; boxes.size() == present.size()). Absent
  // agents and boxes with zero length or width are invisible to the rays.
  void update(std::span<const OrientedBox> boxes, std::span<const std::uint8_t> present);

  // Casts config().num_rays rays from `origin_m` around `heading_rad`, writing one range per
  // ray into ranges_m (size num_rays) and, when `hits` is non-empty (size num_rays), what each
  // ray hit. `self_agent` (or -1 for none) is not seen.
  void scan(Vec2 origin_m, double heading_rad, int self_agent, std::span<double> ranges_m,
            std::span<RayHit> hits = {}) const;

  // The ray angles relative to the heading, in ray order (the layout described above).
  std::span<const double> ray_angles_rad() const;

 private:
  struct Impl;
  RangeSensorConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imapsim
