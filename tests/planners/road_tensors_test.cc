#include "planners/road_tensors.h"

#include <gtest/gtest.h>

#include "env/core/error.h"

namespace imapsim::planners {
namespace {

RoadGraph graph() {
  std::vector<Polyline> p(3);
  p[0] = {1, RoadType::kLane, {{100, 0}, {110, 0}, {120, 0}}};
  p[1] = {2, RoadType::kLane, {{100, 3.5}, {120, 3.5}}};
  p[2] = {3, RoadType::kRoadEdge, {{100, 5}, {110, 5}, {200, 5}, {300, 5}}};
  return RoadGraph(std::move(p));
}

TEST(RoadTensors, PolylinesAreExpressedInThePlanningFrame) {
  // Frame of an ego at (100, 0) heading +y: world (110, 0) -> (0, -10).
  const Se2 frame = Se2::to_frame_of({100, 0}, M_PI / 2);
  const auto lane = nearest_lane_tensor(graph(), {105, 3.0}, frame, torch::kFloat64);
  ASSERT_EQ(lane.sizes(), (std::vector<long>{2, 2}));  // the 3.5 m lane is nearer to (105, 3)
  EXPECT_NEAR(lane[0][0].item<double>(), 3.5, 1e-12);
  EXPECT_NEAR(lane[0][1].item<double>(), 0.0, 1e-12);
  EXPECT_NEAR(lane[1][0].item<double>(), 3.5, 1e-12);
  EXPECT_NEAR(lane[1][1].item<double>(), -20.0, 1e-12);
  EXPECT_THROW(nearest_lane_tensor(RoadGraph{}, {0, 0}, frame), Error);
}

TEST(RoadTensors, RoadEdgesNearTheEgo) {
  const Se2 frame = Se2::to_frame_of({100, 0}, 0.0);
  const auto near = road_edge_segments(graph(), {100, 0}, 20.0, frame, torch::kFloat64);
  // Segments (100..110) and (110..200) reach within 20 m of (100, 0); (200..300) does not.
  ASSERT_EQ(near.sizes(), (std::vector<long>{2, 4}));
  EXPECT_TRUE(torch::allclose(near[1], torch::tensor({10.0, 5.0, 100.0, 5.0}, torch::kFloat64)));
  EXPECT_EQ(road_edge_segments(graph(), {100, 0}, 4.0, frame).size(0), 0);
  EXPECT_EQ(road_edge_segments(graph(), {100, 0}, 1000.0, frame).size(0), 3);
}

}  // namespace
}  // namespace imapsim::planners
