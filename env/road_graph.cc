#include "env/road_graph.h"

#include <algorithm>
#include <array>
#include <limits>
#include <utility>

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
  PolylineHit best;
  best.polyline = index;
  best.distance_m = std::numeric_limits<double>::infinity();
  if (pts.empty()) return best;
  if (pts.size() == 1) {
    best.segment = 0;
    best.closest_m = pts[0];
    best.distance_m = (p - pts[0]).norm();
    return best;
  }
  double along = 0.0;
  for (std::size_t s = 0; s + 1 < pts.size(); ++s) {
    const Vec2 a = pts[s], d = pts[s + 1] - pts[s];
    const double len2 = d.dot(d);
    const double u = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    const Vec2 c = a + u * d;
    const double dist = (p - c).norm();
    const double len = std::sqrt(len2);
    if (dist < best.distance_m) {
      best.distance_m = dist;
      best.segment = static_cast<int>(s);
      best.closest_m = c;
      best.along_m = along + u * len;
    }
    along += len;
  }
  return best;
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
