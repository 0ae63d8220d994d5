#include "env/lane_successors.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "env/core/polyline.h"

namespace imapsim {
namespace {

// Points every 0.5 m from a to b (as WOMD samples lanes).
std::vector<Vec2> sampled(Vec2 a, Vec2 b) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.5)));
  std::vector<Vec2> pts;
  for (int k = 0; k <= n; ++k) pts.push_back(a + (static_cast<double>(k) / n) * (b - a));
  return pts;
}

Polyline lane(std::int64_t id, Vec2 a, Vec2 b, RoadType type = RoadType::kLane) {
  return Polyline{id, type, sampled(a, b)};
}

TEST(LaneSuccessors, ContinuesIntoTheLaneStartingAheadInTheSameDirection) {
  const RoadGraph graph({
      lane(0, {0, 0}, {10, 0}),
      lane(1, {10, 4}, {20, 4}),        // the neighbouring lane: 4 m to the side
      lane(2, {10.4, 0.2}, {20, 0.2}),  // the continuation
      lane(3, {10, 0}, {0, 0}),         // the opposite direction, starting at the end
      lane(4, {9, 0}, {19, 0}),         // starts 1 m behind the end: would turn the follower round
      lane(5, {10, 0}, {20, 0}, RoadType::kRoadEdge),
  });
  LaneSuccessors successors(graph);
  EXPECT_EQ(successors.successor(0), 2);
  EXPECT_EQ(successors.successor(2), -1);
  EXPECT_EQ(successors.successor(5), -1);  // not a lane
  // Without the continuation nothing else agrees.
  const RoadGraph alone({lane(0, {0, 0}, {10, 0}), lane(1, {10, 4}, {20, 4}), lane(3, {10, 0}, {0, 0}),
                         lane(4, {9, 0}, {19, 0})});
  LaneSuccessors none(alone);
  EXPECT_EQ(none.successor(0), -1);
}

TEST(LaneSuccessors, AtAForkGoesStraightAndTheRuleBoundsTheJoin) {
  // Both branches start within the fork slack of the end; the turning one is a little closer.
  const RoadGraph graph({
      lane(0, {0, 0}, {10, 0}),
      lane(1, {10.1, 0}, {15, 3}),    // turns left about 31 degrees
      lane(2, {10.4, 0}, {20, 0}),    // straight on
  });
  LaneSuccessors successors(graph);
  EXPECT_EQ(successors.successor(0), 2);
  EXPECT_NEAR(successors.ends(1).start_dir.y, std::sin(std::atan2(3.0, 4.9)), 1e-9);
  // A heading tolerance tighter than the turn leaves the straight branch alone; a join distance
  // shorter than every start leaves none.
  LaneJoinRule tight;
  tight.heading_tolerance_rad = 0.3;
  EXPECT_EQ(LaneSuccessors(graph, tight).successor(0), 2);
  LaneJoinRule short_join;
  short_join.max_join_m = 0.05;
  EXPECT_EQ(LaneSuccessors(graph, short_join).successor(0), -1);
  // Far past the fork slack the closest agreeing start wins even when it turns.
  const RoadGraph far({lane(0, {0, 0}, {10, 0}), lane(1, {10.1, 0}, {15, 3}), lane(2, {12, 0}, {20, 0})});
  LaneSuccessors turning(far);
  EXPECT_EQ(turning.successor(0), 1);
}

TEST(LaneSuccessors, ALaneOfOnePlaceHasNoEndsAndNoSuccessor) {
  const RoadGraph graph({Polyline{0, RoadType::kLane, {{3, 3}, {3, 3}}}, lane(1, {3, 3}, {10, 3})});
  LaneSuccessors successors(graph);
  EXPECT_FALSE(successors.ends(0).usable);
  EXPECT_EQ(successors.successor(0), -1);
  EXPECT_TRUE(successors.ends(1).usable);
  EXPECT_DOUBLE_EQ(successors.ends(1).end_dir.x, 1.0);
}

}  // namespace
}  // namespace imapsim
