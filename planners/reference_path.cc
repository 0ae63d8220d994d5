#include "planners/reference_path.h"

#include <cmath>
#include <algorithm>
#include <limits>

#include "env/core/error.h"
#include "env/core/polyline.h"

namespace imapsim::planners {

namespace {

double angle_of(Vec2 d) { return std::atan2(d.y, d.x); }

// Appends `p` unless it is closer than spacing to the last point.
void push_spaced(std::vector<Vec2>& out, Vec2 p, double spacing) {
  if (out.empty() || (p - out.back()).norm() >= spacing) out.push_back(p);
}

}  // namespace

std::vector<Vec2> lane_chain(const RoadGraph& graph, Vec2 point, const LaneChainOptions& o) {
  const auto hit = graph.nearest(point, RoadType::kLane);
  if (!hit) IMAPSIM_FAIL("lane reference: the road graph has no lane");
  if (hit->distance_m > 10.0)
    IMAPSIM_FAIL("lane reference: the nearest lane is ", hit->distance_m, " m from (", point.x, ", ", point.y,
                 "); give a point on the target lane");
  const auto lines = graph.polylines();
  std::vector<Vec2> out;
  // The first lane, from back_m behind the projection.
  const auto& first = lines[hit->polyline].points_m;
  double along = 0.0;
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (k > 0) along += (first[k] - first[k - 1]).norm();
    if (along >= hit->along_m - o.back_m) push_spaced(out, first[k], o.spacing_m);
  }
  double ahead = along - hit->along_m;
  int current = hit->polyline;
  std::vector<std::uint8_t> used(lines.size(), 0);
  used[current] = 1;
  LaneSuccessors successors(graph, o.join);
  while (ahead < o.length_m && out.size() >= 2) {
    const int next = successors.successor(current);
    if (next < 0 || used[next]) break;
    used[next] = 1;
    const auto& nx = lines[next].points_m;
    for (std::size_t k = 1; k < nx.size(); ++k) {
      ahead += (nx[k] - nx[k - 1]).norm();
      push_spaced(out, nx[k], o.spacing_m);
    }
    current = next;
  }
  if (out.size() < 2) IMAPSIM_FAIL("lane reference: lane ", lines[hit->polyline].id, " has fewer than two points");
  return out;
}

std::vector<Vec2> logged_route(const Track& track, int from_step, double spacing_m) {
  std::vector<Vec2> out;
  for (int t = std::max(0, from_step); t < static_cast<int>(track.position_m.size()); ++t)
    if (track.valid_at(t)) push_spaced(out, track.position_m[t], spacing_m);
  if (out.size() < 2)
    IMAPSIM_FAIL("route reference: track ", track.id, " has fewer than two logged positions from step ", from_step);
  return out;
}

double heading_at(std::span<const Vec2> polyline, Vec2 p) {
  IMAPSIM_CHECK(polyline.size() >= 2, "heading_at: a polyline needs two points");
  const PolylinePoint c = closest_on_polyline(polyline, p);
  return angle_of(polyline[c.segment + 1] - polyline[c.segment]);
}

double distance_to(std::span<const Vec2> polyline, Vec2 p) { return closest_on_polyline(polyline, p).distance_m; }

}  // namespace imapsim::planners
