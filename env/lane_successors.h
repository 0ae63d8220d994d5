#pragma once
// Which lane a lane continues into: the one rule for everything that follows lanes forward (the
// IDM's lane paths, the planners' lane references). WOMD's exported lanes carry no connectivity,
// so a successor is found geometrically: a usable lane (two distinct points) whose first point is
// near this lane's last point, ahead of it rather than behind (behind would turn a follower
// round), at most a lane's half width to its side (further is the neighbouring lane) and heading
// the same way. Of the agreeing starts the closest wins, except that at a fork (starts within
// fork_slack_m of the closest) the straightest continuation wins (ties: the lower index), so a
// follower goes straight on.
#include <numbers>
#include <span>
#include <vector>

#include "env/road_graph.h"

namespace imapsim {

struct LaneJoinRule {
  double max_join_m = 3.0;                             // lane end to the next lane's start
  double heading_tolerance_rad = std::numbers::pi / 4;  // between end and start directions
  double max_back_m = 0.5;                             // the start may lie this far behind the end
  double max_lateral_m = 1.0;                          // and this far to its side
  double fork_slack_m = 0.5;                           // starts this close to the closest: a fork
};

// A lane's end points and smoothed end directions (env/core/polyline.h's smoothed_direction).
struct LaneEnds {
  bool usable = false;  // >= 2 points, not all at one place
  Vec2 first, last;
  Vec2 start_dir, end_dir;
};

// The successors of a road graph's lanes under one rule, each found on first request and kept
// (the IDM asks for a handful of lanes per episode out of hundreds). Not thread-safe: one per
// user. Indices are RoadGraph::polylines() indices; non-lane polylines have no ends and no
// successor.
class LaneSuccessors {
 public:
  LaneSuccessors() = default;
  LaneSuccessors(const RoadGraph& graph, const LaneJoinRule& rule = {});

  const LaneJoinRule& rule() const { return rule_; }
  const LaneEnds& ends(int lane) const { return ends_.at(static_cast<std::size_t>(lane)); }
  // The lane that `lane` continues into, -1 when none agrees.
  int successor(int lane);

 private:
  bool joins(const LaneEnds& from, const LaneEnds& next) const;

  const RoadGraph* graph_ = nullptr;
  LaneJoinRule rule_;
  std::vector<LaneEnds> ends_;
  std::vector<int> successor_;  // -2: not asked yet
};

}  // namespace imapsim
