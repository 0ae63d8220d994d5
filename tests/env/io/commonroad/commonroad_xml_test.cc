// What the CommonRoad reader makes of a small hand-written scene (commonroad_test_doc.h): map
// polylines and links, tracks, parked objects, the ego, scene lengths, the type table.
#include "env/io/commonroad/commonroad_xml.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "env/io/commonroad/commonroad_map.h"
#include "tests/env/io/commonroad/commonroad_test_doc.h"

namespace imapsim {
namespace {

using testing::commonroad_test_doc;

const Polyline& only(const Scenario& s, RoadType type, std::int64_t id) {
  const Polyline* found = nullptr;
  for (int i : s.road_graph.of_type(type))
    if (s.road_graph.polylines()[i].id == id) {
      EXPECT_EQ(found, nullptr) << "two " << to_string(type) << " polylines of lanelet " << id;
      found = &s.road_graph.polylines()[i];
    }
  if (!found) throw std::runtime_error("no polyline");
  return *found;
}

int count_of(const Scenario& s, RoadType type, std::int64_t id) {
  int n = 0;
  for (int i : s.road_graph.of_type(type)) n += s.road_graph.polylines()[i].id == id;
  return n;
}

TEST(CommonRoadXml, LaneletsGiveCentreLinesBoundsAndLinks) {
  const Scenario s = parse_commonroad_xml(commonroad_test_doc(), "test.xml");
  EXPECT_EQ(s.name, "TEST_Small-1_1_T-1");
  EXPECT_EQ(s.scenario_id, "TEST_Small-1_1_T-1");
  ASSERT_EQ(s.road_graph.of_type(RoadType::kLane).size(), 3u);
  // Centre of lanelet 1: the mean of y = 0 and y = 3.5, from x = 0 to 20, points <= 0.5 m apart.
  const Polyline& lane1 = only(s, RoadType::kLane, 1);
  ASSERT_EQ(lane1.points_m.size(), 41u);
  for (std::size_t i = 0; i < lane1.points_m.size(); ++i) {
    EXPECT_NEAR(lane1.points_m[i].y, 1.75, 1e-12);
    EXPECT_NEAR(lane1.points_m[i].x, 0.5 * static_cast<double>(i), 1e-12);
  }
  EXPECT_EQ(lane1.successor_ids, std::vector<std::int64_t>{3});
  EXPECT_TRUE(lane1.predecessor_ids.empty());
  EXPECT_EQ(only(s, RoadType::kLane, 3).predecessor_ids, std::vector<std::int64_t>{1});
  // The bound between 1 and 2 (written with 2 and 3 vertices) is one road line; every bound
  // without a neighbour is a road edge: 1 right, 2 left, 3 both.
  EXPECT_EQ(s.road_graph.of_type(RoadType::kRoadLine).size(), 1u);
  EXPECT_EQ(count_of(s, RoadType::kRoadLine, 1), 1);
  EXPECT_EQ(count_of(s, RoadType::kRoadEdge, 1), 1);
  EXPECT_EQ(count_of(s, RoadType::kRoadEdge, 2), 1);
  EXPECT_EQ(count_of(s, RoadType::kRoadEdge, 3), 2);
  EXPECT_EQ(s.road_graph.size(), 3u + 1u + 4u);
  for (const Polyline& p : s.road_graph.polylines())
    for (std::size_t i = 1; i < p.points_m.size(); ++i) EXPECT_LE((p.points_m[i] - p.points_m[i - 1]).norm(), 0.5 + 1e-12);
  const Polyline& edge = only(s, RoadType::kRoadEdge, 2);
  EXPECT_EQ(edge.points_m.front(), (Vec2{0, 7}));
  EXPECT_EQ(edge.points_m.back(), (Vec2{20, 7}));
}

TEST(CommonRoadXml, BoundsCrossingAnotherLaneAreJunctionInteriorAndDropped) {
  // Lanelet 4 turns across lanelet 3 (a junction): the bounds of both that cross the other's
  // centre go; lanelet 3's centre line and lanelet 1's curb stay.
  const std::string doc = testing::edit_in(
      commonroad_test_doc(), "</lanelet>\n  <trafficSign", "<trafficSign",
      testing::cr_lanelet(4, testing::cr_point(25, -5) + testing::cr_point(35, 10),
                          testing::cr_point(27, -5) + testing::cr_point(37, 10), "") + "  <trafficSign");
  const Scenario s = parse_commonroad_xml(doc, "test.xml");
  EXPECT_EQ(s.road_graph.of_type(RoadType::kLane).size(), 4u);
  EXPECT_EQ(count_of(s, RoadType::kRoadEdge, 4), 0);
  EXPECT_EQ(count_of(s, RoadType::kRoadEdge, 3), 0);
  EXPECT_EQ(count_of(s, RoadType::kRoadEdge, 1), 1);
  EXPECT_EQ(s.road_graph.of_type(RoadType::kRoadEdge).size(), 2u);  // 1 right, 2 left
  EXPECT_EQ(s.road_graph.of_type(RoadType::kRoadLine).size(), 1u);
}

TEST(CommonRoadXml, UnequalBoundsAverageAtEqualFractionsOfLength) {
  const auto c = commonroad::centre_line({{0, 2}, {10, 2}}, {{0, 0}, {4, 0}, {10, 0}});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR(c[1].x, 5.0, 1e-12);
  EXPECT_NEAR(c[1].y, 1.0, 1e-12);
  const auto d = commonroad::densify({{0, 0}, {0, 0}, {1.2, 0}}, 0.5);
  ASSERT_EQ(d.size(), 4u);  // the repeated point dropped, 1.2 m cut into three 0.4 m pieces
  EXPECT_NEAR(d[1].x, 0.4, 1e-12);
}

TEST(CommonRoadXml, ObstaclesBecomeTracksWithSpeedAlongTheHeading) {
  const Scenario s = parse_commonroad_xml(commonroad_test_doc(31), "test.xml");
  EXPECT_EQ(s.num_steps, 31);
  EXPECT_EQ(s.current_step, 10);
  EXPECT_DOUBLE_EQ(s.dt_s, 0.1);
  ASSERT_EQ(s.tracks.size(), 4u);
  const Track& car = s.tracks[s.find_track(100)];
  EXPECT_EQ(car.type, AgentType::kVehicle);
  EXPECT_DOUBLE_EQ(car.length_m, 4.5);
  EXPECT_DOUBLE_EQ(car.width_m, 1.8);
  EXPECT_TRUE(car.valid_over(0, 30));
  EXPECT_NEAR(car.position_m[30].x, 32.0, 1e-9);
  EXPECT_NEAR(car.velocity_mps[7].x, 10.0, 1e-12);
  EXPECT_NEAR(car.velocity_mps[7].y, 0.0, 1e-12);
  ASSERT_TRUE(car.goal_m);
  EXPECT_NEAR(car.goal_m->x, 32.0, 1e-9);
  const Track& walker = s.tracks[s.find_track(101)];
  EXPECT_EQ(walker.type, AgentType::kPedestrian);
  EXPECT_DOUBLE_EQ(walker.length_m, 0.8);  // circle: 2r x 2r
  EXPECT_NEAR(walker.velocity_mps[3].x, 0.0, 1e-12);
  EXPECT_NEAR(walker.velocity_mps[3].y, 1.5, 1e-12);
}

TEST(CommonRoadXml, StaticObstaclesAreParkedAndNeverTheEgo) {
  const Scenario s = parse_commonroad_xml(commonroad_test_doc(), "test.xml");
  const int parked = s.find_track(200);
  ASSERT_EQ(parked, 3);  // after the dynamic obstacles
  const Track& p = s.tracks[parked];
  EXPECT_EQ(p.type, AgentType::kVehicle);
  EXPECT_TRUE(p.valid_over(0, s.num_steps - 1));
  for (int k = 0; k < s.num_steps; ++k) {
    EXPECT_EQ(p.velocity_mps[k], (Vec2{0, 0}));
    EXPECT_EQ(p.position_m[k], p.position_m[0]);
    EXPECT_DOUBLE_EQ(p.heading_rad[k], 0.5);
  }
  // The parked car stands at the cars' centroid: were it a candidate, it would be the ego.
  EXPECT_EQ(s.ego_rule, EgoRule::kNearestToCentroid);
  ASSERT_GE(s.ego_index, 0);
  EXPECT_NE(s.ego_index, parked);
  EXPECT_EQ(s.ego().type, AgentType::kVehicle);
  EXPECT_TRUE(s.ego().valid_at(s.current_step));
}

TEST(CommonRoadXml, ScenesOfAnyLengthLoad) {
  const Scenario short_scene = parse_commonroad_xml(commonroad_test_doc(3), "short.xml");
  EXPECT_EQ(short_scene.num_steps, 3);
  EXPECT_EQ(short_scene.current_step, 2);
  EXPECT_GE(short_scene.ego_index, 0);
  const Scenario long_scene = parse_commonroad_xml(commonroad_test_doc(250), "long.xml");
  EXPECT_EQ(long_scene.num_steps, 250);
  EXPECT_EQ(long_scene.current_step, 10);
  EXPECT_TRUE(long_scene.tracks[0].valid_over(0, 249));
}

TEST(CommonRoadXml, ObstacleLeavingEarlyIsInvalidAfterItsLastState) {
  std::string doc = commonroad_test_doc(31);
  // Obstacle 101's trajectory ends after step 5.
  const auto start = doc.find("<dynamicObstacle id=\"101\">");
  const auto cut = doc.find("<state><position>", doc.find("<time><exact>5</exact>", start));
  doc.erase(cut, doc.find("</trajectory>", start) - cut);
  const Scenario s = parse_commonroad_xml(doc, "test.xml");
  const Track& t = s.tracks[s.find_track(101)];
  EXPECT_TRUE(t.valid_over(0, 5));
  EXPECT_FALSE(t.valid_at(6));
  EXPECT_TRUE(std::isnan(t.position_m[6].x));  // nothing readable where the track is invalid
  EXPECT_EQ(s.num_steps, 31);                   // the others still run to step 30
}

TEST(CommonRoadXml, TypeTable) {
  for (const char* v : {"car", "truck", "bus", "taxi", "priorityVehicle", "parkedVehicle"})
    EXPECT_EQ(commonroad_agent_type(v), AgentType::kVehicle) << v;
  for (const char* c : {"bicycle", "motorcycle"}) EXPECT_EQ(commonroad_agent_type(c), AgentType::kCyclist) << c;
  EXPECT_EQ(commonroad_agent_type("pedestrian"), AgentType::kPedestrian);
  for (const char* o : {"unknown", "train", "constructionZone", "roadBoundary", "building", "pillar", "median"})
    EXPECT_EQ(commonroad_agent_type(o), AgentType::kOther) << o;
  EXPECT_FALSE(commonroad_agent_type("Car"));
  EXPECT_FALSE(commonroad_agent_type(""));
}

TEST(CommonRoadXml, ProbeLooksAtTheRootElement) {
  EXPECT_TRUE(looks_like_commonroad_xml("<commonRoad timeStepSize=\"0.1\">"));
  EXPECT_TRUE(looks_like_commonroad_xml("\xEF\xBB\xBF<?xml version=\"1.0\"?>\n<!-- c -->\n<commonRoad>"));
  EXPECT_TRUE(looks_like_commonroad_xml(commonroad_test_doc().substr(0, 300)));
  EXPECT_FALSE(looks_like_commonroad_xml("<commonRoadX>"));
  EXPECT_FALSE(looks_like_commonroad_xml("<?xml version=\"1.0\"?><osm>"));
  EXPECT_FALSE(looks_like_commonroad_xml("{\"objects\": []}"));
  EXPECT_FALSE(looks_like_commonroad_xml("<!-- never closed"));
  EXPECT_FALSE(looks_like_commonroad_xml(""));
}

}  // namespace
}  // namespace imapsim
