#pragma once
// Reference paths for the planners' lane term, in the scene frame (metres): a lane followed
// forward through its successors, or the ego's logged route. Successors follow the project's one
// lane-joining rule (env/lane_successors.h), the one the IDM drives by.
#include <span>
#include <vector>

#include "env/lane_successors.h"
#include "env/road_graph.h"
#include "env/scenario.h"

namespace imapsim::planners {

struct LaneChainOptions {
  double back_m = 20.0;            // kept behind the projection of the start point
  double length_m = 200.0;         // ahead of it, through successors
  LaneJoinRule join = {};          // which lane continues the current one
  double spacing_m = 1.0;          // output points at most this far apart (resampled down)
};

// The kLane polyline nearest to `point`, from back_m behind the projection of `point` to
// length_m ahead of it, continued through successors (a lane met twice ends the chain). Throws Error when the graph has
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
