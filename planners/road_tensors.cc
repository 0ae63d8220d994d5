#include "planners/road_tensors.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "env/core/error.h"
#include "env/core/polyline.h"

namespace imapsim::planners {
torch::Tensor polyline_tensor(std::span<const Vec2> points, const Se2& frame, torch::Dtype dtype) {
  auto out = torch::empty({static_cast<long>(points.size()), 2}, torch::kFloat64);
  auto acc = out.accessor<double, 2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2 p = frame.apply(points[i]);
    acc[static_cast<long>(i)][0] = p.x, acc[static_cast<long>(i)][1] = p.y;
  }
  return out.to(dtype);
}

torch::Tensor nearest_lane_tensor(const RoadGraph& graph, Vec2 world_point, const Se2& frame, torch::Dtype dtype) {
  const auto hit = graph.nearest(world_point, RoadType::kLane);
  if (!hit) IMAPSIM_FAIL("reference lane: the road graph has no lane polyline");
  return polyline_tensor(graph.polylines()[static_cast<std::size_t>(hit->polyline)].points_m, frame, dtype);
}

torch::Tensor road_edge_segments(const RoadGraph& graph, Vec2 centre, double radius_m, const Se2& frame,
                                 torch::Dtype dtype) {
  std::vector<double> flat;
  for (int index : graph.of_type(RoadType::kRoadEdge)) {
    const auto& pts = graph.polylines()[static_cast<std::size_t>(index)].points_m;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      if ((centre - closest_on_segment(centre, pts[i], pts[i + 1]).point).norm() > radius_m) continue;
      const Vec2 a = frame.apply(pts[i]), b = frame.apply(pts[i + 1]);
      flat.insert(flat.end(), {a.x, a.y, b.x, b.y});
    }
  }
  const long s = static_cast<long>(flat.size() / 4);
  return torch::tensor(flat, torch::kFloat64).reshape({s, 4}).to(dtype);
}

EdgeField road_edge_field(const RoadGraph& graph, Vec2 centre, const Se2& frame, const EdgeFieldConfig& config) {
  // Every segment that can reach a cell of the grid: within the grid's half diagonal + cap.
  const double reach = config.half_extent_m * std::sqrt(2.0) + config.cap_m;
  const Vec2 c = frame.apply(centre);
  return EdgeField(road_edge_segments(graph, centre, reach, frame, torch::kFloat64), c.x, c.y, config);
}

}  // namespace imapsim::planners
