#include "env/lane_successors.h"

#include <cmath>
#include <limits>

#include "env/core/polyline.h"

namespace imapsim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

LaneSuccessors::LaneSuccessors(const RoadGraph& graph, const LaneJoinRule& rule)
    : graph_(&graph), rule_(rule), ends_(graph.size()), successor_(graph.size(), -2) {
  for (int i : graph.of_type(RoadType::kLane)) {
    const auto& pts = graph.polylines()[static_cast<std::size_t>(i)].points_m;
    LaneEnds& e = ends_[static_cast<std::size_t>(i)];
    if (pts.size() < 2 || (pts.back() - pts.front()).norm() < 1e-6) continue;
    e.usable = true;
    e.first = pts.front();
    e.last = pts.back();
    e.start_dir = smoothed_direction(pts, 0);
    e.end_dir = smoothed_direction(pts, static_cast<int>(pts.size()) - 2);
  }
}

bool LaneSuccessors::joins(const LaneEnds& from, const LaneEnds& next) const {
  const Vec2 d = next.first - from.last;
  return d.dot(from.end_dir) >= -rule_.max_back_m && std::fabs(from.end_dir.cross(d)) <= rule_.max_lateral_m &&
         angle_between(next.start_dir, from.end_dir) <= rule_.heading_tolerance_rad;
}

int LaneSuccessors::successor(int lane) {
  int& known = successor_.at(static_cast<std::size_t>(lane));
  if (known != -2) return known;
  const LaneEnds& from = ends_[static_cast<std::size_t>(lane)];
  known = -1;
  if (!from.usable) return known;
  const auto& lanes = graph_->of_type(RoadType::kLane);
  // Pass 1: the closest agreeing start. Pass 2: among starts within fork_slack_m of it, the
  // straightest.
  double closest = kInf;
  for (int i : lanes) {
    const LaneEnds& next = ends_[static_cast<std::size_t>(i)];
    if (i == lane || !next.usable) continue;
    const double d = (next.first - from.last).norm();
    if (d <= rule_.max_join_m && d < closest && joins(from, next)) closest = d;
  }
  if (closest == kInf) return known;
  double best_angle = kInf;
  for (int i : lanes) {
    const LaneEnds& next = ends_[static_cast<std::size_t>(i)];
    if (i == lane || !next.usable) continue;
    const double d = (next.first - from.last).norm();
    const double angle = angle_between(next.start_dir, from.end_dir);
    if (d <= closest + rule_.fork_slack_m && joins(from, next) && angle < best_angle) {
      known = i;
      best_angle = angle;
    }
  }
  return known;
}

}  // namespace imapsim
