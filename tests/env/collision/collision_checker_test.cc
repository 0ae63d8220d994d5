#include "env/collision/collision_checker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "env/core/error.h"
#include "tests/env/collision/reference_geometry.h"

namespace imapsim {
namespace {

using testing::corners;
using testing::make_box;
using testing::reference_distance;
using testing::sat_separation;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();


OrientedBox random_box(std::mt19937_64& rng, double extent_m) {
  std::uniform_real_distribution<double> pos(-extent_m, extent_m), yaw(-kPi, kPi), len(0.5, 6.0),
      wid(0.3, 2.5);
  return make_box(pos(rng), pos(rng), yaw(rng), len(rng), wid(rng));
}

// ---- Single pairs, hand-built. ----

TEST(BoxesOverlap, TouchingIsNotACollision) {
  const auto a = make_box(0, 0, 0, 4, 2);
  EXPECT_FALSE(boxes_overlap(a, make_box(4, 0, 0, 4, 2)));   // faces touch along x
  EXPECT_FALSE(boxes_overlap(a, make_box(0, 2, 0, 4, 2)));   // faces touch along y
  EXPECT_FALSE(boxes_overlap(a, make_box(4, 2, 0, 4, 2)));   // corners touch
  EXPECT_NEAR(box_distance(a, make_box(4, 0, 0, 4, 2)), 0.0, 1e-6);
}

TEST(BoxesOverlap, SeparatedByOneCentimetre) {
  const auto a = make_box(0, 0, 0, 4, 2);
  const auto b = make_box(4.01, 0, 0, 4, 2);
  EXPECT_FALSE(boxes_overlap(a, b));
  EXPECT_NEAR(box_distance(a, b), 0.01, 1e-6);
}

TEST(BoxesOverlap, OverlapByOneCentimetre) {
  const auto a = make_box(0, 0, 0, 4, 2);
  const auto b = make_box(3.99, 0.3, 0, 4, 2);
  EXPECT_TRUE(boxes_overlap(a, b));
  EXPECT_NEAR(box_distance(a, b), -0.01, 1e-6);
}

TEST(BoxesOverlap, RotatedFortyFiveDegrees) {
  // a: 2 x 2 axis-aligned at the origin. b: 2 x 2 turned 45 degrees, so its corner reaches
  // sqrt(2) towards a: the boxes touch at x = 1 + sqrt(2).
  const auto a = make_box(0, 0, 0, 2, 2);
  const double touch_x = 1.0 + std::sqrt(2.0);
  EXPECT_TRUE(boxes_overlap(a, make_box(touch_x - 0.01, 0, kPi / 4, 2, 2)));
  EXPECT_FALSE(boxes_overlap(a, make_box(touch_x + 0.01, 0, kPi / 4, 2, 2)));
  EXPECT_NEAR(box_distance(a, make_box(touch_x + 0.5, 0, kPi / 4, 2, 2)), 0.5, 1e-6);
  // Corner into face: the translation that separates them is the corner's depth, 0.01.
  EXPECT_NEAR(box_distance(a, make_box(touch_x - 0.01, 0, kPi / 4, 2, 2)), -0.01, 1e-5);
  // Both turned 45 degrees, offset along the diagonal: face-to-face gap.
  const auto c = make_box(0, 0, kPi / 4, 2, 2);
  const double d = 3.0 / std::sqrt(2.0);  // centres 3 m apart along the diagonal
  EXPECT_NEAR(box_distance(c, make_box(d, d, kPi / 4, 2, 2)), 1.0, 1e-6);
}

TEST(BoxesOverlap, FullyContained) {
  const auto big = make_box(0, 0, 0, 10, 10);
  const auto small = make_box(1, 1, 0.3, 1, 1);
  EXPECT_TRUE(boxes_overlap(big, small));
  EXPECT_TRUE(boxes_overlap(small, big));
  EXPECT_NEAR(box_distance(big, small), reference_distance(big, small), 1e-5);
  EXPECT_LT(box_distance(big, small), -4.0);
}

TEST(BoxesOverlap, FarApart) {
  const auto a = make_box(0, 0, 0, 4, 2);
  EXPECT_FALSE(boxes_overlap(a, make_box(100, 0, 0, 4, 2)));
  EXPECT_NEAR(box_distance(a, make_box(100, 0, 0, 4, 2)), 96.0, 1e-6);
}

TEST(BoxDistance, AnalyticAxisAligned) {
  // FCL issue 508: libccd gave 3.16 for a 3 m gap; GST_INDEP must give 3.
  const auto a = make_box(0, 0, 0, 1, 1);
  EXPECT_NEAR(box_distance(a, make_box(4, 0, 0, 1, 1)), 3.0, 1e-6);
  EXPECT_NEAR(box_distance(a, make_box(4, 0.4, 0, 1, 1)), 3.0, 1e-6);
  EXPECT_NEAR(box_distance(a, make_box(0, -4, 0, 1, 1)), 3.0, 1e-6);
  // Corner to corner: (3, 4) gap -> 5.
  EXPECT_NEAR(box_distance(a, make_box(4, 5, 0, 1, 1)), 5.0, 1e-6);
  // Different sizes: 4 x 2 and 2 x 1, 3 m between facing sides.
  EXPECT_NEAR(box_distance(make_box(0, 0, 0, 4, 2), make_box(6, 0, 0, 2, 1)), 3.0, 1e-6);
}

TEST(BoxDistance, AnalyticRotated) {
  // b turned 45 degrees: its corner is sqrt(2) from its centre, facing a's side at x = 1.
  const auto a = make_box(0, 0, 0, 2, 2);
  EXPECT_NEAR(box_distance(a, make_box(5, 0, kPi / 4, 2, 2)), 5.0 - std::sqrt(2.0) - 1.0, 1e-6);
  // Same pair turned as a whole by 30 degrees: distances are invariant.
  const double t = kPi / 6;
  const auto ar = make_box(0, 0, t, 2, 2);
  const auto br = make_box(5 * std::cos(t), 5 * std::sin(t), t + kPi / 4, 2, 2);
  EXPECT_NEAR(box_distance(ar, br), 5.0 - std::sqrt(2.0) - 1.0, 1e-6);
}

TEST(BoxesOverlap, ZeroSizeBoxesArePointsAndSegments) {
  const auto a = make_box(0, 0, 0, 4, 2);
  EXPECT_TRUE(boxes_overlap(a, make_box(1, 0.5, 0.3, 0, 0)));      // a point inside
  EXPECT_TRUE(boxes_overlap(make_box(1, 0.5, 0, 0, 0), a));         // either order
  EXPECT_NEAR(box_distance(make_box(1, 0.5, 0, 0, 0), a), -0.5, 1e-6);
  EXPECT_FALSE(boxes_overlap(a, make_box(3, 0, 0, 0, 0)));         // a point outside
  EXPECT_NEAR(box_distance(a, make_box(3, 0, 0, 0, 0)), 1.0, 1e-6);
  EXPECT_NEAR(box_distance(a, make_box(1.5, 0, 0, 0, 0)), -0.5, 1e-6);
  EXPECT_TRUE(boxes_overlap(a, make_box(0, 1, kPi / 2, 1, 0)));    // a segment across the side
  EXPECT_NEAR(box_distance(a, make_box(0, 3, kPi / 2, 1, 0)), 1.5, 1e-6);
  CollisionChecker checker{RoadGraph{}};
  const std::vector<OrientedBox> boxes = {a, make_box(1, 0.5, 0, 0, 0)};
  checker.update(boxes, std::vector<std::uint8_t>{1, 1});
  EXPECT_EQ(checker.overlapping_pairs(), (std::vector<std::pair<int, int>>{{0, 1}}));
}

TEST(BoxesOverlap, RejectsDegenerateBoxes) {
  const auto a = make_box(0, 0, 0, 4, 2);
  EXPECT_THROW(boxes_overlap(a, make_box(1, 0, 0, -1, 2)), ContractError);
  EXPECT_THROW(boxes_overlap(a, make_box(std::nan(""), 0, 0, 4, 2)), ContractError);
  OrientedBox no_heading = a;
  no_heading.cos_heading = no_heading.sin_heading = 0;
  EXPECT_THROW(box_distance(a, no_heading), ContractError);
}

// ---- Randomized comparison with the reference. ----

TEST(BoxesOverlap, MatchesSeparatingAxisTestOnRandomPairs) {
  std::mt19937_64 rng(20261213);
  int overlaps = 0, compared = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const auto a = random_box(rng, 4.0), b = random_box(rng, 4.0);
    const double sep = sat_separation(a, b);
    if (std::abs(sep) < 1e-5) continue;  // within the touching band: either answer is fine
    ++compared;
    const bool expected = sep < 0;
    overlaps += expected;
    ASSERT_EQ(boxes_overlap(a, b), expected) << "trial " << trial << " separation " << sep;
    ASSERT_EQ(boxes_overlap(b, a), expected) << "trial " << trial;
  }
  EXPECT_GT(compared, 4900);
  EXPECT_GT(overlaps, 1000);            // both outcomes well represented
  EXPECT_LT(overlaps, compared - 1000);
}

TEST(BoxDistance, MatchesBruteForceOnRandomPairs) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 3000; ++trial) {
    const auto a = random_box(rng, 6.0), b = random_box(rng, 6.0);
    const double expected = reference_distance(a, b);
    ASSERT_NEAR(box_distance(a, b), expected, 1e-5) << "trial " << trial;
    ASSERT_EQ(box_distance(a, b), box_distance(b, a)) << "trial " << trial;  // bit-identical
  }
}

// ---- The checker: broad phase, presence, moves. ----

std::vector<std::pair<int, int>> reference_pairs(const std::vector<OrientedBox>& boxes,
                                                 const std::vector<std::uint8_t>& present) {
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = i + 1; j < boxes.size(); ++j)
      if (present[i] && present[j] && sat_separation(boxes[i], boxes[j]) < 0)
        pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
  return pairs;
}

TEST(CollisionChecker, DetectsOverlapAfterAMove) {
  CollisionChecker checker{RoadGraph{}};
  std::vector<OrientedBox> boxes = {make_box(0, 0, 0, 4, 2), make_box(10, 0, 0, 4, 2),
                                    make_box(0, 10, 0, 4, 2)};
  std::vector<std::uint8_t> present = {1, 1, 1};
  checker.update(boxes, present);
  EXPECT_TRUE(checker.overlapping_pairs().empty());
  // Move agent 2 onto agent 0 with the same presence (manager refit path, no re-registration):
  // missed if the AABB is not recomputed and the manager not updated.
  boxes[2] = make_box(1, 0.5, 0.2, 4, 2);
  checker.update(boxes, present);
  EXPECT_EQ(checker.overlapping_pairs(), (std::vector<std::pair<int, int>>{{0, 2}}));
  std::vector<std::uint8_t> collided(3);
  checker.collided(collided);
  EXPECT_EQ(collided, (std::vector<std::uint8_t>{1, 0, 1}));
  // And away again.
  boxes[2] = make_box(-20, 0, 0, 4, 2);
  checker.update(boxes, present);
  EXPECT_TRUE(checker.overlapping_pairs().empty());
}

TEST(CollisionChecker, IgnoresAbsentAgents) {
  CollisionChecker checker{RoadGraph{}};
  std::vector<OrientedBox> boxes = {make_box(0, 0, 0, 4, 2), make_box(1, 0, 0, 4, 2),
                                    make_box(6, 0, 0, 4, 2)};
  std::vector<std::uint8_t> present = {1, 0, 1};
  boxes[1].center_m.x = std::nan("");  // absent boxes are never read, even broken ones
  checker.update(boxes, present);
  EXPECT_TRUE(checker.overlapping_pairs().empty());
  std::vector<double> nearest(3);
  checker.nearest_agent_distance(nearest);
  EXPECT_NEAR(nearest[0], 2.0, 1e-6);
  EXPECT_EQ(nearest[1], kInf);
  EXPECT_NEAR(nearest[2], 2.0, 1e-6);
  EXPECT_THROW(checker.distance(0, 1), ContractError);
  // Agent 1 appears: the manager is rebuilt with it.
  // x-extents: agent 0 [-2, 2], agent 1 [1.5, 5.5], agent 2 [4, 8].
  boxes[1] = make_box(3.5, 0, 0, 4, 2);
  present[1] = 1;
  checker.update(boxes, present);
  EXPECT_EQ(checker.overlapping_pairs(), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}}));
  checker.nearest_agent_distance(nearest);
  EXPECT_NEAR(nearest[0], -0.5, 1e-5);  // 0.5 m of overlap along x
  EXPECT_NEAR(nearest[1], -1.5, 1e-5);  // the deeper of its two overlaps
  EXPECT_NEAR(nearest[2], -1.5, 1e-5);
}

TEST(CollisionChecker, NearestAgentDistanceIsTheMinimumOverOthers) {
  CollisionChecker checker{RoadGraph{}};
  const std::vector<OrientedBox> boxes = {make_box(0, 0, 0, 4, 2), make_box(7, 0, 0, 4, 2),
                                          make_box(0, 5, 0, 4, 2), make_box(50, 50, 0, 4, 2)};
  const std::vector<std::uint8_t> present = {1, 1, 1, 1};
  checker.update(boxes, present);
  std::vector<double> nearest(4);
  checker.nearest_agent_distance(nearest);
  EXPECT_NEAR(nearest[0], 3.0, 1e-6);  // to agent 2 (3 m) rather than agent 1 (3 m along x too)
  EXPECT_NEAR(nearest[1], 3.0, 1e-6);
  EXPECT_NEAR(nearest[2], 3.0, 1e-6);
  EXPECT_NEAR(nearest[3], reference_distance(boxes[3], boxes[1]), 1e-6);
  EXPECT_NEAR(checker.distance(1, 2), reference_distance(boxes[1], boxes[2]), 1e-6);
}

TEST(CollisionChecker, PairsMatchReferenceOnRandomScenes) {
  std::mt19937_64 rng(99);
  CollisionChecker checker{RoadGraph{}};
  std::bernoulli_distribution keep(0.9);
  int total_pairs = 0;
  for (int scene = 0; scene < 200; ++scene) {
    const int n = 5 + scene % 40;
    std::vector<OrientedBox> boxes;
    std::vector<std::uint8_t> present;
    for (int i = 0; i < n; ++i) {
      boxes.push_back(random_box(rng, 15.0));
      present.push_back(keep(rng));
    }
    bool ambiguous = false;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) ambiguous |= std::abs(sat_separation(boxes[i], boxes[j])) < 1e-5;
    if (ambiguous) continue;
    checker.update(boxes, present);  // one checker for all scenes: sizes and sets change
    const auto expected = reference_pairs(boxes, present);
    total_pairs += static_cast<int>(expected.size());
    ASSERT_EQ(checker.overlapping_pairs(), expected) << "scene " << scene;
    std::vector<double> nearest(n);
    checker.nearest_agent_distance(nearest);
    for (int i = 0; i < n; ++i) {
      double want = kInf;
      for (int j = 0; j < n; ++j)
        if (j != i && present[i] && present[j]) want = std::min(want, reference_distance(boxes[i], boxes[j]));
      if (want == kInf) {
        EXPECT_EQ(nearest[i], kInf);
      } else {
        ASSERT_NEAR(nearest[i], want, 1e-5) << "scene " << scene << " agent " << i;
      }
    }
  }
  EXPECT_GT(total_pairs, 200);
}

// The checker decides clearly penetrating pairs without FCL (collision_checker.cc,
// clearly_penetrating); its decisions must equal FCL's (boxes_overlap) on every pair, with no
// ambiguity allowance: random scenes, plus pairs whose overlap lies on either side of the
// filter's margin (0.1 mm above the touch tolerance) and of the touch tolerance itself, for
// agents and for a thin road-edge-like box.
TEST(CollisionChecker, DecisionsWithoutFclEqualFclOnEveryPair) {
  std::mt19937_64 rng(2026);
  CollisionChecker checker{RoadGraph{}};
  int pairs = 0, overlaps = 0;
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  for (int scene = 0; scene < 150; ++scene) {
    std::vector<OrientedBox> boxes;
    for (int i = 0; i < 30; ++i) boxes.push_back(random_box(rng, 6.0));
    // Pairs set at a chosen overlap along x: a box, then a copy shifted so that the overlap is
    // depth (for an axis-aligned pair the penetration is exactly that).
    for (double depth : {1e-4 + 1e-6 + 1e-9, 1e-4 + 1e-6 - 1e-9, 1e-6 + 1e-9, 1e-6 - 1e-9, 2e-4, 5e-5}) {
      const double thin = scene % 2 ? 1e-3 : 1.8;
      OrientedBox a = make_box(40.0 + 10.0 * boxes.size(), 0, 0, 4.5, 1.9);
      OrientedBox b = make_box(a.center_m.x + 0.5 * (4.5 + 3.0) - depth, 0.3, 0, 3.0, thin);
      if (scene % 3 == 0) {  // the same pair rotated as a whole
        const double h = yaw(rng), c = std::cos(h), sn = std::sin(h);
        for (OrientedBox* box : {&a, &b}) {
          const Vec2 p = box->center_m;
          box->center_m = {c * p.x - sn * p.y, sn * p.x + c * p.y};
          const double bc = box->cos_heading, bs = box->sin_heading;
          box->cos_heading = c * bc - sn * bs;
          box->sin_heading = sn * bc + c * bs;
        }
      }
      boxes.push_back(a);
      boxes.push_back(b);
    }
    const std::vector<std::uint8_t> present(boxes.size(), 1);
    checker.update(boxes, present);
    std::vector<std::pair<int, int>> want;
    for (int i = 0; i < static_cast<int>(boxes.size()); ++i)
      for (int j = i + 1; j < static_cast<int>(boxes.size()); ++j) {
        ++pairs;
        if (boxes_overlap(boxes[i], boxes[j])) want.emplace_back(i, j);
      }
    overlaps += static_cast<int>(want.size());
    ASSERT_EQ(checker.overlapping_pairs(), want) << "scene " << scene;
  }
  EXPECT_GT(overlaps, 1000) << "too few overlapping pairs to test the filter (" << pairs << " pairs)";
}

TEST(CollisionChecker, ResultsDoNotDependOnHistory) {
  std::mt19937_64 rng(5);
  std::vector<OrientedBox> boxes;
  for (int i = 0; i < 30; ++i) boxes.push_back(random_box(rng, 10.0));
  const std::vector<std::uint8_t> all(30, 1);
  CollisionChecker fresh{RoadGraph{}}, moved{RoadGraph{}};
  std::vector<OrientedBox> elsewhere = boxes;
  for (auto& b : elsewhere) b.center_m = b.center_m + Vec2{30, -40};
  moved.update(elsewhere, all);
  moved.update(boxes, all);
  fresh.update(boxes, all);
  EXPECT_EQ(fresh.overlapping_pairs(), moved.overlapping_pairs());
  std::vector<double> d1(30), d2(30);
  fresh.nearest_agent_distance(d1);
  moved.nearest_agent_distance(d2);
  for (int i = 0; i < 30; ++i) EXPECT_DOUBLE_EQ(d1[i], d2[i]) << i;
}

TEST(CollisionChecker, RejectsBadInput) {
  CollisionChecker checker{RoadGraph{}};
  const std::vector<OrientedBox> boxes = {make_box(0, 0, 0, 4, 2)};
  const std::vector<std::uint8_t> two = {1, 1};
  EXPECT_THROW(checker.update(boxes, two), ContractError);
  std::vector<OrientedBox> bad = {make_box(0, 0, 0, -1, 2)};
  const std::vector<std::uint8_t> one = {1};
  EXPECT_THROW(checker.update(bad, one), ContractError);
  checker.update(boxes, one);
  std::vector<std::uint8_t> wrong_size(3);
  EXPECT_THROW(checker.offroad(wrong_size), ContractError);
  EXPECT_THROW(checker.distance(0, 5), ContractError);
}

// ---- Road edges. ----

// A straight road edge along y = 0 from x = x0 to x1, sampled every 0.5 m as in WOMD.
Polyline straight_edge(double x0, double x1, double y) {
  Polyline p;
  p.type = RoadType::kRoadEdge;
  for (double x = x0; x <= x1 + 1e-9; x += 0.5) p.points_m.push_back({x, y});
  return p;
}

TEST(CollisionChecker, OffroadWhenCrossingARoadEdge) {
  Polyline lane;  // lanes are not edges: never offroad
  lane.type = RoadType::kLane;
  lane.points_m = {{-50, 5}, {50, 5}};
  CollisionChecker checker{RoadGraph({straight_edge(-50, 50, 0), lane})};
  EXPECT_EQ(checker.num_road_edge_segments(), 200);
  const std::vector<OrientedBox> boxes = {
      make_box(0, 2, 0, 4, 2),         // side at y = 1: 1 m inside
      make_box(3, 0.5, 0, 4, 2),       // straddles the edge
      make_box(10, 2.1, kPi / 2, 4, 2),  // turned: lower end at y = 0.1
      make_box(20, -3, 0.3, 4, 2),     // wholly on the other side
      make_box(30, 5, 0, 4, 2),        // on the lane line only
      make_box(-10, 1.0, 0, 4, 2),     // exactly touching the edge line
  };
  const std::vector<std::uint8_t> present(boxes.size(), 1);
  checker.update(boxes, present);
  std::vector<std::uint8_t> offroad(boxes.size());
  checker.offroad(offroad);
  // The edge is a 1 mm rectangle, so touching the line overlaps it by 0.5 mm: a crossing.
  EXPECT_EQ(offroad, (std::vector<std::uint8_t>{0, 1, 0, 0, 0, 1}));
  EXPECT_NEAR(checker.road_edge_distance(0), 1.0, 1e-6);
  EXPECT_EQ(checker.road_edge_distance(1), 0.0);
  EXPECT_NEAR(checker.road_edge_distance(2), 0.1, 1e-6);
  EXPECT_NEAR(checker.road_edge_distance(3), reference_distance(boxes[3], make_box(20, 0, 0, 100, 1e-9)),
              1e-3);
  EXPECT_NEAR(checker.road_edge_distance(4), 4.0, 1e-6);
}

TEST(CollisionChecker, SkipsRepeatedPointsAndSinglePointEdges) {
  Polyline repeated = straight_edge(0, 20, 0);  // 40 segments
  repeated.points_m.insert(repeated.points_m.begin() + 5, repeated.points_m[5]);
  repeated.points_m.push_back(repeated.points_m.back());  // a zero-length last segment
  Polyline single;
  single.type = RoadType::kRoadEdge;
  single.points_m = {{3, 3}};
  CollisionChecker checker{RoadGraph({single, repeated})};
  EXPECT_EQ(checker.num_road_edge_segments(), 40);
  // Boxes over the start, the middle and the end of the edge: all offroad; one beside it not.
  const std::vector<OrientedBox> boxes = {make_box(0.2, 0, 0.5, 1, 1), make_box(10, 0, 0, 1, 1),
                                          make_box(19.9, 0, 0, 1, 1), make_box(3, 3, 0, 1, 1)};
  checker.update(boxes, std::vector<std::uint8_t>(4, 1));
  std::vector<std::uint8_t> offroad(4);
  checker.offroad(offroad);
  EXPECT_EQ(offroad, (std::vector<std::uint8_t>{1, 1, 1, 0}));
  EXPECT_NEAR(checker.road_edge_distance(3), 2.5, 1e-6);
}

TEST(CollisionChecker, RoadEdgeDistancePastThePolylineEnd) {
  CollisionChecker checker{RoadGraph({straight_edge(0, 10, 0)})};
  const std::vector<OrientedBox> boxes = {make_box(-3, 0, 0, 2, 1)};
  checker.update(boxes, std::vector<std::uint8_t>{1});
  EXPECT_NEAR(checker.road_edge_distance(0), 2.0, 1e-3);  // end cap: within half the thickness
}

TEST(CollisionChecker, OffroadMatchesReferenceOnRandomBoxes) {
  // A closed square road edge (40 m side): a box is offroad when it crosses the boundary.
  Polyline square;
  square.type = RoadType::kRoadEdge;
  for (double t = 0; t < 40; t += 0.5) square.points_m.push_back({t - 20, -20});
  for (double t = 0; t < 40; t += 0.5) square.points_m.push_back({20, t - 20});
  for (double t = 0; t < 40; t += 0.5) square.points_m.push_back({20 - t, 20});
  for (double t = 0; t <= 40; t += 0.5) square.points_m.push_back({-20, 20 - t});
  CollisionChecker checker{RoadGraph({square})};
  const OrientedBox inner = make_box(0, 0, 0, 40, 40);
  std::mt19937_64 rng(3);
  std::vector<OrientedBox> boxes;
  for (int i = 0; i < 400; ++i) boxes.push_back(random_box(rng, 24.0));
  const std::vector<std::uint8_t> present(boxes.size(), 1);
  checker.update(boxes, present);
  std::vector<std::uint8_t> offroad(boxes.size());
  checker.offroad(offroad);
  int crossing = 0;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    // Crossing = overlaps the square but is not contained in it (1 mm band either way).
    const auto c = corners(boxes[i]);
    const bool all_inside = std::all_of(c.begin(), c.end(), [](Vec2 p) {
      return std::abs(p.x) < 20 - 1e-3 && std::abs(p.y) < 20 - 1e-3;
    });
    const bool all_outside_band = sat_separation(boxes[i], inner) > 1e-3;
    const bool near_band = std::any_of(c.begin(), c.end(), [](Vec2 p) {
      return std::abs(std::abs(p.x) - 20) < 2e-3 || std::abs(std::abs(p.y) - 20) < 2e-3;
    });
    if (near_band) continue;
    const bool expected = !all_inside && !all_outside_band;
    crossing += expected;
    EXPECT_EQ(offroad[i], expected ? 1 : 0) << "box " << i;
  }
  EXPECT_GT(crossing, 30);
}

}  // namespace
}  // namespace imapsim
