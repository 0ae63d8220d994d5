#include "env/road_graph.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "env/core/polyline.h"

namespace imapsim {

namespace {
constexpr std::array<std::string_view, kNumRoadTypes> kRoadTypeNames = {
    "lane", "road_line", "road_edge", "crosswalk", "stop_sign", "speed_bump", "driveway"};
}  // namespace

std::string_view to_string(RoadType type) { return kRoadTypeNames.at(static_cast<int>(type)); }

std::optional<RoadType> parse_road_type(std::string_view name) {
  for (int i = 0; i < kNumRoadTypes; ++i)
    if (kRoadTypeNames[i] == name) return static_cast<RoadType>(i);
  return std::nullopt;
}

RoadGraph::RoadGraph(std::vector<Polyline> polylines) : polylines_(std::move(polylines)) { index(); }

void RoadGraph::index() {
  for (auto& list : by_type_) list.clear();
  for (int i = 0; i < static_cast<int>(polylines_.size()); ++i)
    by_type_[static_cast<int>(polylines_[i].type)].push_back(i);
}

PolylineHit RoadGraph::project(int index, Vec2 p) const {
  const auto& pts = polylines_.at(static_cast<std::size_t>(index)).points_m;
  const PolylinePoint c = closest_on_polyline(pts, p);
  PolylineHit hit;
  hit.polyline = index;
  hit.segment = c.segment;
  hit.distance_m = c.distance_m;
  hit.closest_m = c.point;
  if (pts.size() < 2 || c.segment < 0) return hit;
  const auto segment_length = [&](std::size_t k) {
    const Vec2 d = pts[k + 1] - pts[k];
    return std::sqrt(d.dot(d));
  };
  double along = 0.0;
  for (std::size_t k = 0; k < static_cast<std::size_t>(c.segment); ++k) along += segment_length(k);
  hit.along_m = along + c.u * segment_length(static_cast<std::size_t>(c.segment));
  return hit;
}

std::optional<PolylineHit> RoadGraph::nearest(Vec2 p, RoadType type) const {
  std::optional<PolylineHit> best;
  for (int i : of_type(type)) {
    PolylineHit hit = project(i, p);
    if (hit.segment >= 0 && (!best || hit.distance_m < best->distance_m)) best = hit;
  }
  return best;
}

std::vector<PolylineHit> RoadGraph::within(Vec2 p, double radius_m, RoadType type) const {
  std::vector<PolylineHit> hits;
  for (int i : of_type(type)) {
    PolylineHit hit = project(i, p);
    if (hit.segment >= 0 && hit.distance_m <= radius_m) hits.push_back(hit);
  }
  std::sort(hits.begin(), hits.end(), [](const PolylineHit& a, const PolylineHit& b) {
    return a.distance_m < b.distance_m || (a.distance_m == b.distance_m && a.polyline < b.polyline);
  });
  return hits;
}

void RoadGraph::transform(const Se2& t) {
  for (auto& line : polylines_)
    for (auto& pt : line.points_m) pt = t.apply(pt);
}

}  // namespace imapsim
