#include "learning/segment_distances.h"

#include <gtest/gtest.h>

#include <cmath>

#include "env/core/error.h"

namespace imapsim::learning {
namespace {

TEST(SegmentDistances, PointSegmentDistances) {
  const auto seg = torch::tensor({{0.0, 0.0, 10.0, 0.0}, {5.0, 5.0, 5.0, 5.0}}, torch::kFloat64);
  const auto pts = torch::tensor({{{3.0, 4.0}, {-3.0, 4.0}}, {{12.0, 0.0}, {5.0, 2.0}}}, torch::kFloat64);
  const auto d = point_segment_distances(pts, seg);  // [2, 2, 2]
  ASSERT_EQ(d.sizes(), (std::vector<long>{2, 2, 2}));
  EXPECT_DOUBLE_EQ(d[0][0][0].item<double>(), 4.0);               // above the segment
  EXPECT_DOUBLE_EQ(d[0][1][0].item<double>(), 5.0);               // beyond its start: to (0, 0)
  EXPECT_DOUBLE_EQ(d[1][0][0].item<double>(), 2.0);               // beyond its end
  EXPECT_DOUBLE_EQ(d[0][0][1].item<double>(), std::hypot(2.0, 1.0));  // zero-length segment = point
  EXPECT_DOUBLE_EQ(d[1][1][1].item<double>(), 3.0);
}

TEST(SegmentDistances, PolylineDistance) {
  const auto line = torch::tensor({{0.0, 2.0}, {10.0, 2.0}, {10.0, 12.0}}, torch::kFloat64);
  const auto pts = torch::tensor({{5.0, 0.0}, {12.0, 5.0}, {11.0, 1.0}}, torch::kFloat64);
  const auto d = point_polyline_distance(pts, line);
  EXPECT_DOUBLE_EQ(d[0].item<double>(), 2.0);
  EXPECT_DOUBLE_EQ(d[1].item<double>(), 2.0);
  EXPECT_DOUBLE_EQ(d[2].item<double>(), std::sqrt(2.0));
  const auto single = torch::tensor({{1.0, 1.0}}, torch::kFloat64);
  EXPECT_DOUBLE_EQ(point_polyline_distance(pts, single)[0].item<double>(), std::hypot(4.0, 1.0));
  EXPECT_THROW(point_polyline_distance(pts, torch::zeros({0, 2}, torch::kFloat64)), ContractError);
}

TEST(SegmentDistances, EachBatchRowHasItsOwnSegments) {
  // Two batch rows of two points each; row 0 has a segment on y = 0, row 1 one on x = 0.
  const auto pts = torch::tensor({{{3.0, 4.0}, {0.0, 1.0}}, {{3.0, 4.0}, {0.0, 1.0}}}, torch::kFloat64);  // [2, 2, 2]
  const auto seg = torch::tensor({{{0.0, 0.0, 10.0, 0.0}}, {{0.0, 0.0, 0.0, 10.0}}}, torch::kFloat64);  // [2, 1, 4]
  const auto d2 = point_segment_sq_distances(pts, seg.unsqueeze(1));  // [2, 2, 1]
  ASSERT_EQ(d2.sizes(), (std::vector<long>{2, 2, 1}));
  EXPECT_DOUBLE_EQ(d2[0][0][0].item<double>(), 16.0);
  EXPECT_DOUBLE_EQ(d2[0][1][0].item<double>(), 1.0);
  EXPECT_DOUBLE_EQ(d2[1][0][0].item<double>(), 9.0);
  EXPECT_DOUBLE_EQ(d2[1][1][0].item<double>(), 0.0);
  EXPECT_THROW(point_segment_sq_distances(pts, torch::zeros({4}, torch::kFloat64)), ContractError);
}

}  // namespace
}  // namespace imapsim::learning
