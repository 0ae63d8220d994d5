#include "env/core/polyline.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace imapsim {
namespace {

TEST(Polyline, ProjectsOntoASegmentAndClampsToItsEnds) {
  const Vec2 a{0, 0}, b{10, 0};
  const SegmentPoint mid = closest_on_segment({4, 3}, a, b);
  EXPECT_DOUBLE_EQ(mid.u, 0.4);
  EXPECT_EQ(mid.point, (Vec2{4, 0}));
  EXPECT_EQ(closest_on_segment({-5, 1}, a, b).u, 0.0);
  EXPECT_EQ(closest_on_segment({15, -1}, a, b).point, b);
  // A zero-length segment answers its one point instead of dividing by zero.
  const SegmentPoint point = closest_on_segment({3, 4}, a, a);
  EXPECT_EQ(point.u, 0.0);
  EXPECT_EQ(point.point, a);
}

TEST(Polyline, FindsTheNearestSegmentWithinTheSearchedRange) {
  const std::vector<Vec2> l{{0, 0}, {10, 0}, {10, 10}, {20, 10}};
  const PolylinePoint all = closest_on_polyline(l, {12, 6});
  EXPECT_EQ(all.segment, 1);
  EXPECT_DOUBLE_EQ(all.u, 0.6);
  EXPECT_DOUBLE_EQ(all.distance_m, 2.0);
  // Searching only the last segment finds its nearest point, farther away.
  const PolylinePoint last = closest_on_polyline(l, {12, 6}, 2, 2);
  EXPECT_EQ(last.segment, 2);
  EXPECT_EQ(last.point, (Vec2{12, 10}));
  EXPECT_DOUBLE_EQ(last.distance_m, 4.0);
  // The range is clipped to the polyline; an empty one finds nothing.
  EXPECT_EQ(closest_on_polyline(l, {12, 6}, -3, 99).segment, 1);
  const PolylinePoint none = closest_on_polyline(l, {12, 6}, 2, 1);
  EXPECT_EQ(none.segment, -1);
  EXPECT_TRUE(std::isinf(none.distance_m));
}

TEST(Polyline, TheFirstSegmentWinsATieAndOnePointIsItsOwnNearest) {
  // (5, 5) is equally far from the first and the last segment.
  const std::vector<Vec2> u_shape{{0, 0}, {0, 10}, {10, 10}, {10, 0}};
  const PolylinePoint tie = closest_on_polyline(u_shape, {5, 5});
  EXPECT_EQ(tie.segment, 0);
  EXPECT_DOUBLE_EQ(tie.distance_m, 5.0);
  const std::vector<Vec2> one{{1, 1}};
  const PolylinePoint p = closest_on_polyline(one, {4, 5});
  EXPECT_EQ(p.segment, 0);
  EXPECT_DOUBLE_EQ(p.distance_m, 5.0);
  EXPECT_EQ(closest_on_polyline(std::vector<Vec2>{}, {4, 5}).segment, -1);
}

}  // namespace
}  // namespace imapsim
