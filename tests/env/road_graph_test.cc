#include "env/road_graph.h"

#include <gtest/gtest.h>

namespace imapsim {
namespace {

RoadGraph make_graph() {
  std::vector<Polyline> lines;
  lines.push_back({10, RoadType::kLane, {{0, 0}, {10, 0}, {20, 0}}});
  lines.push_back({11, RoadType::kLane, {{0, 4}, {20, 4}}});
  lines.push_back({12, RoadType::kRoadEdge, {{0, -2}, {20, -2}}});
  lines.push_back({13, RoadType::kStopSign, {{5, 5}}});
  return RoadGraph(std::move(lines));
}

TEST(RoadGraph, QueriesByType) {
  const RoadGraph g = make_graph();
  EXPECT_EQ(g.of_type(RoadType::kLane), (std::vector<int>{0, 1}));
  EXPECT_EQ(g.of_type(RoadType::kRoadEdge), (std::vector<int>{2}));
  EXPECT_TRUE(g.of_type(RoadType::kCrosswalk).empty());
  EXPECT_FALSE(g.nearest({0, 0}, RoadType::kCrosswalk).has_value());
}

TEST(RoadGraph, NearestProjectsOntoSegments) {
  const RoadGraph g = make_graph();
  const auto hit = g.nearest({15, 1}, RoadType::kLane);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->polyline, 0);
  EXPECT_EQ(hit->segment, 1);
  EXPECT_NEAR(hit->distance_m, 1.0, 1e-12);
  EXPECT_NEAR(hit->along_m, 15.0, 1e-12);
  EXPECT_NEAR(hit->closest_m.x, 15.0, 1e-12);
}

TEST(RoadGraph, WithinSortsByDistance) {
  const RoadGraph g = make_graph();
  const auto hits = g.within({5, 3}, 5.0, RoadType::kLane);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].polyline, 1);
  EXPECT_EQ(hits[1].polyline, 0);
  EXPECT_TRUE(g.within({5, 3}, 0.5, RoadType::kLane).empty());
}

TEST(RoadGraph, SinglePointFeatures) {
  const RoadGraph g = make_graph();
  const auto hit = g.nearest({5, 8}, RoadType::kStopSign);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->distance_m, 3.0, 1e-12);
}

TEST(RoadGraph, TransformMovesPoints) {
  RoadGraph g = make_graph();
  g.transform(Se2{0.0, {1, 1}});
  EXPECT_EQ(g.polylines()[0].points_m[0], (Vec2{1, 1}));
}

}  // namespace
}  // namespace imapsim
