#pragma once
// Agent-agent and agent-road-edge collision checks and distances, built on FCL 0.7.
//
// Conventions (all 2-D; FCL works in 3-D, see collision_checker.cc for how that is hidden):
// - Touching is not a collision (Waymax convention): two boxes collide only when they
//   penetrate by more than kTouchToleranceM. Boxes 1 cm apart, or sharing an edge exactly,
//   do not collide.
// - Agent-agent distances are signed: the gap (>= 0) when apart, minus the penetration depth
//   (the 2-D minimum translation distance) when they overlap.
// - Road edges (RoadType::kRoadEdge polylines) are boundaries with no inside: an agent is
//   offroad when its box crosses (intersects) any road-edge segment, and a road-edge distance
//   is never negative. Edge segments are modelled as rectangles kRoadEdgeThicknessM thick, so
//   edge results are exact to within half that thickness (0.5 mm).
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "env/env_state.h"
#include "env/road_graph.h"

namespace imapsim {

// Penetration at or below this counts as touching, not as a collision or a crossing.
inline constexpr double kTouchToleranceM = 1e-6;
// Thickness of the rectangle that stands for one road-edge segment.
inline constexpr double kRoadEdgeThicknessM = 1e-3;

// True when the boxes penetrate by more than kTouchToleranceM. Boxes must have finite
// centres, a (cos, sin) heading of non-zero length, and length and width >= 0 (contract; a
// zero size makes a segment or a point, as some WOMD agents are).
bool boxes_overlap(const OrientedBox& a, const OrientedBox& b);
// Signed distance between the boxes: gap when apart, -penetration depth when overlapping.
double box_distance(const OrientedBox& a, const OrientedBox& b);

// The static road-edge geometry of one scene: one thin box per kRoadEdge segment and their
// broad-phase tree, built once. Immutable after construction, so any number of checkers (one
// per environment or thread) can share it and query it at the same time.
class RoadEdgeGeometry {
 public:
  // Builds the geometry from the graph's kRoadEdge polylines (the graph is not referenced
  // afterwards). Zero-length segments are skipped.
  explicit RoadEdgeGeometry(const RoadGraph& roads);
  ~RoadEdgeGeometry();
  RoadEdgeGeometry(const RoadEdgeGeometry&) = delete;
  RoadEdgeGeometry& operator=(const RoadEdgeGeometry&) = delete;

  int num_segments() const;

 private:
  friend class CollisionChecker;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Collision state of one scene: a shared RoadEdgeGeometry and this checker's agent boxes,
// replaced every step by update(). Queries are deterministic: the same boxes give the same
// results, independent of the history of updates. Const queries share this checker's scratch
// space: one checker must not be queried from two threads at once (use one per thread; they
// can share the road edges).
class CollisionChecker {
 public:
  explicit CollisionChecker(std::shared_ptr<const RoadEdgeGeometry> road_edges);
  // Builds its own RoadEdgeGeometry from the graph.
  explicit CollisionChecker(const RoadGraph& roads);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  // Sets this step's agent boxes (index = agent index; boxes.size() == present.size()).
  // Agents with present[i] == 0 are ignored by every query; their boxes are not read.
  void update(std::span<const OrientedBox> boxes, std::span<const std::uint8_t> present);

  // Number of agents given to the last update() (0 before the first).
  int num_agents() const;
  // Number of road-edge segments in the static geometry.
  int num_road_edge_segments() const;

  // Every pair (i, j), i < j, of present agents that collide, sorted ascending.
  std::vector<std::pair<int, int>> overlapping_pairs() const;
  // out[i] = 1 when present agent i collides with another present agent, else 0.
  // out.size() == num_agents().
  void collided(std::span<std::uint8_t> out) const;
  // out[i] = 1 when present agent i crosses a road edge, else 0. out.size() == num_agents().
  void offroad(std::span<std::uint8_t> out) const;

  // Signed distance between present agents a and b (see box_distance).
  double distance(int a, int b) const;
  // out[i] = signed distance from present agent i to the nearest other present agent;
  // +infinity when there is none or when i is absent. out.size() == num_agents().
  void nearest_agent_distance(std::span<double> out) const;
  // Distance (>= 0; 0 when crossing) from present agent `agent` to the nearest road-edge
  // segment; +infinity when the scene has no road edges.
  double road_edge_distance(int agent) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imapsim
