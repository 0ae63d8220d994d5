#pragma once
// Reference paths for the planners' lane term, in the scene frame (metres): a lane followed
// forward through its successors, or the ego's logged route. The road graph of the JSON export
// carries no lane connectivity, so successors are found geometrically (a lane that starts where
// the current one ends, in nearly the same direction), which is how WOMD's lane pieces join.
#include <span>
#include <vector>

#include "env/road_graph.h"
#include "env/scenario.h"

namespace imapsim::planners {

struct LaneChainOptions {
  double back_m = 20.0;            // kept behind the projection of the start point
  double length_m = 200.0;         // ahead of it, through successors
  double join_distance_m = 1.0;    // a successor starts within this of the current end
  double join_angle_rad = 0.6;     // and turns by at most this
  double spacing_m = 1.0;          // output points at most this far apart (resampled down)
};

// The kLane polyline nearest to `point`, from back_m behind the projection of `point` to
// length_m ahead of it, continued through geometric successors. Throws Error when the graph has
// no lane or the nearest lane is farther than 10 m from `point`.
std::vector<Vec2> lane_chain(const RoadGraph& graph, Vec2 point, const LaneChainOptions& options = {});

// The track's valid positions from `from_step` on (points closer than spacing_m to the previous
// kept point are dropped). Throws Error when fewer than two points remain.
std::vector<Vec2> logged_route(const Track& track, int from_step, double spacing_m = 1.0);

// Heading (rad) of the polyline's tangent at the point closest to `p`.
double heading_at(std::span<const Vec2> polyline, Vec2 p);
// Distance from `p` to the polyline.
double distance_to(std::span<const Vec2> polyline, Vec2 p);

}  // namespace imapsim::planners
