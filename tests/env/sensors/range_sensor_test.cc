#include "env/sensors/range_sensor.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "env/core/error.h"

namespace imapsim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-4;  // Box2D works in float

OrientedBox make_box(double x, double y, double heading_rad, double length_m, double width_m) {
  OrientedBox b;
  b.center_m = {x, y};
  b.cos_heading = std::cos(heading_rad);
  b.sin_heading = std::sin(heading_rad);
  b.length_m = length_m;
  b.width_m = width_m;
  return b;
}

Polyline polyline(RoadType type, std::vector<Vec2> points) {
  Polyline p;
  p.type = type;
  p.points_m = std::move(points);
  return p;
}

// A lane first (not an edge: invisible), then a wall at x = 10 sampled every 0.5 m.
RoadGraph wall_at_x10() {
  std::vector<Vec2> wall;
  for (double y = -50; y <= 50; y += 0.5) wall.push_back({10, y});
  return RoadGraph({polyline(RoadType::kLane, {{5, -50}, {5, 50}}), polyline(RoadType::kRoadEdge, wall)});
}

RangeSensorConfig rays(int n, double max_range_m = 50) {
  RangeSensorConfig c;
  c.num_rays = n;
  c.max_range_m = max_range_m;
  return c;
}

TEST(RangeSensor, WallAtKnownDistance) {
  RangeSensor sensor(wall_at_x10(), rays(8));
  std::vector<double> r(8);
  std::vector<RayHit> hits(8);
  sensor.scan({0, 0}, 0.0, -1, r, hits);
  EXPECT_NEAR(r[0], 10.0, kTol);                     // straight ahead
  EXPECT_NEAR(r[1], 10.0 * std::sqrt(2.0), kTol);    // 45 degrees left
  EXPECT_NEAR(r[7], 10.0 * std::sqrt(2.0), kTol);    // 45 degrees right
  for (int k : {2, 3, 4, 5, 6}) EXPECT_EQ(r[k], 50.0) << k;
  EXPECT_EQ(hits[0].kind, RayHit::Kind::kRoadEdge);
  EXPECT_EQ(hits[0].index, 1);  // the polyline's index in the graph
  EXPECT_EQ(hits[4].kind, RayHit::Kind::kNothing);
  // Facing +y, the wall is on the right: ray 6 (270 degrees counter-clockwise) sees it.
  sensor.scan({0, 0}, kPi / 2, -1, r, hits);
  EXPECT_NEAR(r[6], 10.0, kTol);
  EXPECT_EQ(r[2], 50.0);
  // The wall is seen from behind too (two-sided edges).
  sensor.scan({20, 0}, kPi, -1, r);
  EXPECT_NEAR(r[0], 10.0, kTol);
}

TEST(RangeSensor, SensorsSharingRoadEdgesSeeTheirOwnAgents) {
  const auto roads = std::make_shared<const RoadEdgeRays>(wall_at_x10());
  RangeSensor a(roads, rays(8)), b(roads, rays(8)), own(wall_at_x10(), rays(8));
  // a: a car 5 m ahead, in front of the wall; b: a car beyond the wall; own: the same as a.
  const std::vector<std::uint8_t> present{1};
  a.update(std::vector<OrientedBox>{make_box(6, 0, 0, 2, 2)}, present);
  b.update(std::vector<OrientedBox>{make_box(14, 0, 0, 2, 2)}, present);
  own.update(std::vector<OrientedBox>{make_box(6, 0, 0, 2, 2)}, present);
  std::vector<double> ra(8), rb(8), ro(8);
  std::vector<RayHit> ha(8), hb(8);
  a.scan({0, 0}, 0.0, -1, ra, ha);
  b.scan({0, 0}, 0.0, -1, rb, hb);
  own.scan({0, 0}, 0.0, -1, ro);
  EXPECT_NEAR(ra[0], 5.0, kTol);  // the nearer agent, not the wall behind it
  EXPECT_EQ(ha[0].kind, RayHit::Kind::kAgent);
  EXPECT_NEAR(rb[0], 10.0, kTol);  // the wall, not the agent behind it
  EXPECT_EQ(hb[0].kind, RayHit::Kind::kRoadEdge);
  EXPECT_EQ(ra, ro);
  RangeSensorConfig blind = rays(8);
  blind.see_road_edges = false;
  EXPECT_NO_THROW(RangeSensor(nullptr, blind));
  EXPECT_THROW(RangeSensor(nullptr, rays(8)), Error);
}

TEST(RangeSensor, NothingInRangeGivesMaxRange) {
  RangeSensor sensor(wall_at_x10(), rays(16, 8.0));  // the wall is 10 m away, range 8 m
  const std::vector<OrientedBox> boxes = {make_box(30, 30, 0, 4, 2)};
  sensor.update(boxes, std::vector<std::uint8_t>{1});
  std::vector<double> r(16);
  std::vector<RayHit> hits(16);
  sensor.scan({0, 0}, 0.3, -1, r, hits);
  for (int k = 0; k < 16; ++k) {
    EXPECT_EQ(r[k], 8.0) << k;
    EXPECT_EQ(hits[k].kind, RayHit::Kind::kNothing) << k;
    EXPECT_EQ(hits[k].index, -1) << k;
  }
}

TEST(RangeSensor, BoxAtKnownDistanceAndAngle) {
  RangeSensor sensor(RoadGraph{}, rays(4));
  const std::vector<OrientedBox> boxes = {
      make_box(0, 0, 0, 4, 2),          // the observer
      make_box(0, 20, 0, 4, 2),         // left: lower face at y = 19
      make_box(20, 0, kPi / 4, 2, 2),   // ahead, turned 45 degrees: corner at 20 - sqrt(2)
  };
  sensor.update(boxes, std::vector<std::uint8_t>{1, 1, 1});
  std::vector<double> r(4);
  std::vector<RayHit> hits(4);
  sensor.scan({0, 0}, 0.0, 0, r, hits);
  EXPECT_NEAR(r[0], 20.0 - std::sqrt(2.0), kTol);
  EXPECT_EQ(hits[0].kind, RayHit::Kind::kAgent);
  EXPECT_EQ(hits[0].index, 2);
  EXPECT_NEAR(r[1], 19.0, kTol);
  EXPECT_EQ(hits[1].index, 1);
  EXPECT_EQ(r[2], 50.0);  // the observer's own box is not seen
  EXPECT_EQ(hits[2].kind, RayHit::Kind::kNothing);
  // From outside, the observer's box is seen by others: agent 1 looks down (ray 3 = -90 deg).
  sensor.scan({0, 20}, 0.0, 1, r, hits);
  EXPECT_NEAR(r[3], 19.0, kTol);  // from y = 20 down to the top face at y = 1
  EXPECT_EQ(hits[3].index, 0);
}

TEST(RangeSensor, ReportsTheNearerOfTwoThings) {
  RangeSensor sensor(wall_at_x10(), rays(4));
  std::vector<OrientedBox> boxes = {make_box(5, 0, 0, 2, 2)};  // face at x = 4, wall at 10
  const std::vector<std::uint8_t> present = {1};
  sensor.update(boxes, present);
  std::vector<double> r(4);
  std::vector<RayHit> hits(4);
  sensor.scan({0, 0}, 0.0, -1, r, hits);
  EXPECT_NEAR(r[0], 4.0, kTol);
  EXPECT_EQ(hits[0].kind, RayHit::Kind::kAgent);
  // Moved behind the wall: the wall is nearer now (the move must reach the broad phase).
  boxes[0] = make_box(15, 0, 0, 2, 2);
  sensor.update(boxes, present);
  sensor.scan({0, 0}, 0.0, -1, r, hits);
  EXPECT_NEAR(r[0], 10.0, kTol);
  EXPECT_EQ(hits[0].kind, RayHit::Kind::kRoadEdge);
  // Two boxes on the same ray: the nearer one, whatever their index order.
  boxes = {make_box(8, 0, 0, 1, 1), make_box(3, 0, 0.2, 1, 1)};
  sensor.update(boxes, std::vector<std::uint8_t>{1, 1});
  sensor.scan({0, 0}, 0.0, -1, r, hits);
  EXPECT_EQ(hits[0].index, 1);
  EXPECT_LT(r[0], 3.0);
}

TEST(RangeSensor, AbsentAndEmptyBoxesAreInvisible) {
  RangeSensor sensor(RoadGraph{}, rays(1));
  std::vector<OrientedBox> boxes = {make_box(5, 0, 0, 2, 2), make_box(10, 0, 0, 0, 2)};
  sensor.update(boxes, std::vector<std::uint8_t>{0, 1});
  std::vector<double> r(1);
  sensor.scan({0, 0}, 0.0, -1, r);
  EXPECT_EQ(r[0], 50.0);
  // Agent 0 comes back, a size change is picked up.
  boxes[0] = make_box(5, 0, 0, 4, 2);
  sensor.update(boxes, std::vector<std::uint8_t>{1, 1});
  sensor.scan({0, 0}, 0.0, -1, r);
  EXPECT_NEAR(r[0], 3.0, kTol);
  // Fewer agents than before: the extra bodies disappear.
  sensor.update(std::vector<OrientedBox>{}, std::vector<std::uint8_t>{});
  sensor.scan({0, 0}, 0.0, -1, r);
  EXPECT_EQ(r[0], 50.0);
}

TEST(RangeSensor, ConfigSelectsWhatIsSeen) {
  RangeSensorConfig no_agents = rays(1);
  no_agents.see_agents = false;
  RangeSensorConfig no_edges = rays(1);
  no_edges.see_road_edges = false;
  const std::vector<OrientedBox> boxes = {make_box(5, 0, 0, 2, 2)};
  const std::vector<std::uint8_t> present = {1};
  RangeSensor a(wall_at_x10(), no_agents), b(wall_at_x10(), no_edges);
  a.update(boxes, present);
  b.update(std::vector<OrientedBox>{}, std::vector<std::uint8_t>{});
  std::vector<double> r(1);
  a.scan({0, 0}, 0.0, -1, r);
  EXPECT_NEAR(r[0], 10.0, kTol);
  b.scan({0, 0}, 0.0, -1, r);
  EXPECT_EQ(r[0], 50.0);
}

TEST(RangeSensor, FieldOfViewLayout) {
  RangeSensorConfig c = rays(3);
  c.fov_rad = kPi / 2;
  RangeSensor sensor(wall_at_x10(), c);
  const auto angles = sensor.ray_angles_rad();
  ASSERT_EQ(angles.size(), 3u);
  EXPECT_DOUBLE_EQ(angles[0], -kPi / 4);
  EXPECT_DOUBLE_EQ(angles[1], 0.0);
  EXPECT_DOUBLE_EQ(angles[2], kPi / 4);
  std::vector<double> r(3);
  sensor.scan({0, 0}, 0.0, -1, r);
  EXPECT_NEAR(r[0], 10.0 * std::sqrt(2.0), kTol);
  EXPECT_NEAR(r[1], 10.0, kTol);
  EXPECT_NEAR(r[2], 10.0 * std::sqrt(2.0), kTol);
  RangeSensor full(RoadGraph{}, rays(4));
  EXPECT_DOUBLE_EQ(full.ray_angles_rad()[1], kPi / 2);
}

TEST(RangeSensor, RejectsBadConfigAndSizes) {
  RangeSensorConfig c = rays(0);
  EXPECT_THROW(RangeSensor(RoadGraph{}, c), Error);
  c = rays(4, -1);
  EXPECT_THROW(RangeSensor(RoadGraph{}, c), Error);
  c = rays(4);
  c.fov_rad = std::nan("");
  EXPECT_THROW(RangeSensor(RoadGraph{}, c), Error);
  RangeSensor sensor(RoadGraph{}, rays(4));
  std::vector<double> r(3);
  EXPECT_THROW(sensor.scan({0, 0}, 0, -1, r), ContractError);
  EXPECT_THROW(sensor.update(std::vector<OrientedBox>(2), std::vector<std::uint8_t>(1)), ContractError);
}

// ---- Brute-force reference: every ray against every segment. ----

// Distance along the unit ray (o, d) to segment [a, b], or +inf when it misses.
double ray_segment(Vec2 o, Vec2 d, Vec2 a, Vec2 b) {
  const Vec2 e = b - a, w = a - o;
  const double denom = d.cross(e);
  if (std::abs(denom) < 1e-12) return std::numeric_limits<double>::infinity();  // parallel
  const double t = w.cross(e) / denom, u = w.cross(d) / denom;
  return t >= 0 && u >= 0 && u <= 1 ? t : std::numeric_limits<double>::infinity();
}

std::array<Vec2, 4> corners(const OrientedBox& b) {
  const Vec2 u{b.cos_heading, b.sin_heading}, v{-b.sin_heading, b.cos_heading};
  const double hl = 0.5 * b.length_m, hw = 0.5 * b.width_m;
  return {b.center_m + hl * u + hw * v, b.center_m - hl * u + hw * v, b.center_m - hl * u - hw * v,
          b.center_m + hl * u - hw * v};
}

bool contains(const OrientedBox& b, Vec2 p) {
  const Vec2 r = p - b.center_m;
  return std::abs(r.dot({b.cos_heading, b.sin_heading})) < 0.5 * b.length_m &&
         std::abs(r.dot({-b.sin_heading, b.cos_heading})) < 0.5 * b.width_m;
}

TEST(RangeSensor, MatchesBruteForceOnRandomScenes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(-30, 30), yaw(-kPi, kPi), len(1, 6), wid(0.5, 2.5), step(-3, 3);
  int hits_agent = 0, hits_edge = 0, misses = 0;
  for (int scene = 0; scene < 20; ++scene) {
    // Random wiggly road edges, sampled about every 0.5 m.
    std::vector<Polyline> lines;
    for (int k = 0; k < 6; ++k) {
      std::vector<Vec2> pts = {{pos(rng), pos(rng)}};
      const double heading = yaw(rng);
      for (int i = 0; i < 60; ++i)
        pts.push_back(pts.back() + Vec2{0.5 * std::cos(heading + 0.1 * step(rng)),
                                        0.5 * std::sin(heading + 0.1 * step(rng))});
      lines.push_back(polyline(RoadType::kRoadEdge, pts));
    }
    const RoadGraph roads(lines);
    std::vector<OrientedBox> boxes;
    for (int i = 0; i < 25; ++i) boxes.push_back(make_box(pos(rng), pos(rng), yaw(rng), len(rng), wid(rng)));
    std::vector<std::uint8_t> present(boxes.size(), 1);
    present[3] = 0;
    RangeSensor sensor(roads, rays(90, 40.0));
    sensor.update(boxes, present);
    const int self = scene % 25 == 3 ? 4 : scene % 25;
    const Vec2 origin = boxes[self].center_m;
    const double heading = yaw(rng);
    std::vector<double> r(90);
    std::vector<RayHit> hits(90);
    sensor.scan(origin, heading, self, r, hits);
    for (int k = 0; k < 90; ++k) {
      const double a = heading + sensor.ray_angles_rad()[k];
      const Vec2 d{std::cos(a), std::sin(a)};
      double best = 40.0, second = 40.0;
      RayHit want;
      auto offer = [&](double t, RayHit what) {
        if (t < best) {
          second = best, best = t, want = what;
        } else if (t < second) {
          second = t;
        }
      };
      for (int p = 0; p < static_cast<int>(lines.size()); ++p)
        for (std::size_t i = 0; i + 1 < lines[p].points_m.size(); ++i)
          offer(ray_segment(origin, d, lines[p].points_m[i], lines[p].points_m[i + 1]), {RayHit::Kind::kRoadEdge, p});
      for (int b = 0; b < static_cast<int>(boxes.size()); ++b) {
        if (b == self || !present[b] || contains(boxes[b], origin)) continue;
        const auto c = corners(boxes[b]);
        for (int e = 0; e < 4; ++e) offer(ray_segment(origin, d, c[e], c[(e + 1) % 4]), {RayHit::Kind::kAgent, b});
      }
      ASSERT_NEAR(r[k], best, 2e-3) << "scene " << scene << " ray " << k;
      if (want.kind == RayHit::Kind::kNothing) {
        ++misses;
        EXPECT_EQ(hits[k].kind, RayHit::Kind::kNothing);
      } else if (second - best > 1e-2) {  // a clear winner (not a joint or a corner)
        EXPECT_EQ(hits[k].kind, want.kind) << "scene " << scene << " ray " << k;
        EXPECT_EQ(hits[k].index, want.index) << "scene " << scene << " ray " << k;
        (want.kind == RayHit::Kind::kAgent ? hits_agent : hits_edge)++;
      }
    }
  }
  EXPECT_GT(hits_agent, 100);
  EXPECT_GT(hits_edge, 100);
  EXPECT_GT(misses, 20);
}

TEST(RangeSensor, RepeatedScansAreIdentical) {
  RangeSensor sensor(wall_at_x10(), rays(64));
  std::vector<OrientedBox> boxes;
  for (int i = 0; i < 10; ++i) boxes.push_back(make_box(2.0 * i - 5, 3.0 + 0.5 * i, 0.1 * i, 4, 2));
  const std::vector<std::uint8_t> present(boxes.size(), 1);
  sensor.update(boxes, present);
  std::vector<double> r1(64), r2(64);
  sensor.scan({0, 0}, 0.4, -1, r1);
  sensor.update(boxes, present);
  sensor.scan({0, 0}, 0.4, -1, r2);
  EXPECT_EQ(r1, r2);
}

}  // namespace
}  // namespace imapsim
