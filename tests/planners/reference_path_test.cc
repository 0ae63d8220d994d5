#include "planners/reference_path.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "env/core/error.h"

namespace imapsim::planners {
namespace {

Polyline straight(std::int64_t id, Vec2 a, Vec2 b) {
  std::vector<Vec2> pts;
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.5));
  for (int k = 0; k <= n; ++k) pts.push_back(a + (static_cast<double>(k) / n) * (b - a));
  return Polyline{id, RoadType::kLane, pts};
}

TEST(LaneChain, FollowsSuccessorsByTheSharedRuleAndStopsWhereNoneAgrees) {
  // 0 -> 2 -> 1 along y = 0 (with 0.4 m gaps, as WOMD's lane pieces join); 3 is the oncoming lane.
  const RoadGraph graph({straight(10, {0, 0}, {30, 0}), straight(11, {60.4, 0}, {90, 0}),
                         straight(12, {30.4, 0}, {60, 0}), straight(13, {90, 3}, {0, 3})});
  LaneChainOptions o;
  o.back_m = 5.0;
  o.length_m = 500.0;
  o.spacing_m = 0.1;  // keep every point
  const auto chain = lane_chain(graph, {20, 0.5}, o);
  ASSERT_GE(chain.size(), 2u);
  EXPECT_NEAR(chain.front().x, 15.0, 1e-9);
  EXPECT_NEAR(chain.back().x, 90.0, 1e-9);
  for (const Vec2 p : chain) EXPECT_EQ(p.y, 0.0);
  for (std::size_t k = 1; k < chain.size(); ++k) EXPECT_GT(chain[k].x, chain[k - 1].x);
  // A rule that accepts no gap ends the chain at the first lane's end.
  o.join.max_join_m = 0.1;
  EXPECT_NEAR(lane_chain(graph, {20, 0.5}, o).back().x, 30.0, 1e-9);
}

TEST(LaneChain, ARingOfLanesEndsWhereItMeetsItself) {
  // Four lanes round a square whose corners join exactly, heading tolerance wide enough to turn.
  const RoadGraph graph({straight(0, {0, 0}, {20, 0}), straight(1, {20, 0}, {20, 20}),
                         straight(2, {20, 20}, {0, 20}), straight(3, {0, 20}, {0, 0})});
  LaneChainOptions o;
  o.back_m = 0.0;
  o.length_m = 1000.0;
  o.spacing_m = 0.1;
  o.join.heading_tolerance_rad = 2.0;
  const auto chain = lane_chain(graph, {5, 0}, o);
  EXPECT_NEAR(chain.back().x, 0.0, 1e-9);  // lanes 0, 1, 2, 3 once each, back to the start
  EXPECT_NEAR(chain.back().y, 0.0, 1e-9);
  EXPECT_LE(chain.size(), 200u);  // 151 points: a second lap would double them
}

TEST(LaneChain, NamesThePointFarFromEveryLane) {
  const RoadGraph graph({straight(0, {0, 0}, {20, 0})});
  try {
    lane_chain(graph, {5, 40});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("give a point on the target lane"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace imapsim::planners
