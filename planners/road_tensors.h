#pragma once
// Road-graph geometry as tensors for the reward (reference lane, road edges), expressed in the
// planning frame. The frame is the one the scene tensors use: for WindowDataset scenes,
// Se2::to_frame_of(ego position, ego heading) at the current step.
#include <span>

#include <torch/torch.h>

#include "env/road_graph.h"
#include "planners/edge_field.h"

namespace imapsim::planners {

// Points (world frame) -> [P, 2] in the planning frame.
torch::Tensor polyline_tensor(std::span<const Vec2> points_m, const Se2& frame, torch::Dtype dtype = torch::kFloat32);

// The kLane polyline nearest to `world_point` (e.g. a point on the target lane of a lane change)
// as [P, 2] in the planning frame. Throws Error when the graph has no lane.
torch::Tensor nearest_lane_tensor(const RoadGraph& graph, Vec2 world_point, const Se2& frame,
                                  torch::Dtype dtype = torch::kFloat32);

// kRoadEdge segments within `radius_m` of `world_centre` (some point of the segment within the
// radius) as [S, 4] = (x0, y0, x1, y1) in the planning frame; S may be 0. A radius of the
// distance the ego can cover in the horizon keeps the offroad term's cost at M x H x 3 x S.
torch::Tensor road_edge_segments(const RoadGraph& graph, Vec2 world_centre, double radius_m, const Se2& frame,
                                 torch::Dtype dtype = torch::kFloat32);

// The road edges around `world_centre` (usually the ego's position) as a distance field in the
// planning frame, covering centre +- config.half_extent_m.
EdgeField road_edge_field(const RoadGraph& graph, Vec2 world_centre, const Se2& frame, const EdgeFieldConfig& config = {});

}  // namespace imapsim::planners
