#pragma once
// Road graph: typed polylines as given by the data (WOMD samples them about every 0.5 m; we
// keep the points as given, no resampling; CommonRoad's sparse lanelet bounds are densified to
// WOMD's spacing by its reader) with queries by type and by distance.
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "env/core/geometry.h"

namespace imapsim {

enum class RoadType : std::uint8_t {
  kLane = 0, kRoadLine, kRoadEdge, kCrosswalk, kStopSign, kSpeedBump, kDriveway
};
inline constexpr int kNumRoadTypes = 7;
std::string_view to_string(RoadType type);
std::optional<RoadType> parse_road_type(std::string_view name);

struct Polyline {
  std::int64_t id = -1;  // data's feature id, or index in the file
  RoadType type = RoadType::kLane;
  std::vector<Vec2> points_m;
  // Lane connectivity where the data gives it (CommonRoad lanelets): ids of the kLane polylines
  // that this lane continues into / comes from. Plain data: nothing in the graph's queries uses
  // it, and the lane-joining rule (env/lane_successors.h) is geometric, for every source alike.
  // Empty when the data has none (WOMD JSON, TFRecord as read here).
  std::vector<std::int64_t> successor_ids = {};
  std::vector<std::int64_t> predecessor_ids = {};
};

struct PolylineHit {
  int polyline = -1;      // index in RoadGraph::polylines()
  int segment = -1;       // segment [segment, segment + 1] (0 for single-point features)
  double distance_m = 0;  // Euclidean distance from the query point
  Vec2 closest_m;         // closest point on the polyline
  double along_m = 0;     // arc length from the polyline start to closest_m
};

class RoadGraph {
 public:
  RoadGraph() = default;
  explicit RoadGraph(std::vector<Polyline> polylines);

  std::span<const Polyline> polylines() const { return polylines_; }
  std::size_t size() const { return polylines_.size(); }
  bool empty() const { return polylines_.empty(); }

  // Indices of polylines of this type, in file order.
  const std::vector<int>& of_type(RoadType type) const { return by_type_[static_cast<int>(type)]; }

  // Closest polyline of `type` to `p` (nullopt when the graph has none of that type).
  std::optional<PolylineHit> nearest(Vec2 p, RoadType type) const;
  // Every polyline of `type` with some point within `radius_m` of `p`, closest first.
  std::vector<PolylineHit> within(Vec2 p, double radius_m, RoadType type) const;
  // Closest point of polyline `index` to p.
  PolylineHit project(int index, Vec2 p) const;

  // Re-expresses every point in another frame.
  void transform(const Se2& t);

 private:
  void index();
  std::vector<Polyline> polylines_;
  std::vector<int> by_type_[kNumRoadTypes];
};

}  // namespace imapsim
