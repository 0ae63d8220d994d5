#include "env/draw/scene_drawing.h"

#include <gtest/gtest.h>

#include <cmath>

#include "env/core/error.h"
#include "env/draw/frame_renderer.h"

namespace imapsim {
namespace {

Scenario three_tracks() {
  Scenario s;
  s.source = "inline";
  s.num_steps = 3;
  s.current_step = 1;
  for (int i = 0; i < 3; ++i) {
    Track t;
    t.id = 10 + i;
    t.length_m = 4.0 + i;
    t.width_m = 2.0;
    t.type = i == 2 ? AgentType::kPedestrian : AgentType::kVehicle;
    for (int k = 0; k < 3; ++k) {
      t.position_m.push_back({1.0 * i + k, 2.0 * i});
      t.velocity_mps.push_back({1.0, 0.0});
      t.heading_rad.push_back(0.5 * i);
      t.valid.push_back(!(i == 1 && k == 2));
    }
    s.tracks.push_back(t);
  }
  s.road_graph = RoadGraph({Polyline{5, RoadType::kRoadEdge, {{0, 0}, {1, 1}}}, Polyline{6, RoadType::kStopSign, {{3, 3}}}});
  s.ego_index = 0;
  return s;
}

EnvState state_of(const Scenario& s, int step) {
  EnvState st;
  st.step = step;
  for (const Track& t : s.tracks) st.agents.push_back(AgentState::from_pose(t.position_m[step], t.heading_rad[step], 1.0));
  st.present = {1, 1, 0};
  st.collided = {0, 1, 0};
  st.offroad = {1, 0, 0};
  return st;
}

TEST(DescribeScene, CarriesRoadsAgentsRolesFlagsAndEgoLast) {
  const Scenario s = three_tracks();
  const std::vector<std::string> roles = {"imap", "idm", "log_replay"};
  const SceneDrawing d = describe_scene(s, state_of(s, 1), roles, 0);
  ASSERT_EQ(d.roads.size(), 2u);
  EXPECT_EQ(d.roads[1].type, RoadType::kStopSign);
  ASSERT_EQ(d.agents.size(), 2u) << "the absent track is not drawn";
  EXPECT_EQ(d.agents[0].track_id, 11);
  EXPECT_EQ(d.agents[0].role, "idm");
  EXPECT_TRUE(d.agents[0].collided);
  EXPECT_EQ(d.agents[1].track_id, 10) << "ego drawn last, on top";
  EXPECT_TRUE(d.agents[1].is_ego);
  EXPECT_TRUE(d.agents[1].offroad);
  EXPECT_DOUBLE_EQ(d.agents[1].box.length_m, 4.0);
  ASSERT_TRUE(d.ego_position_m.has_value());
  EXPECT_EQ(*d.ego_position_m, (Vec2{1.0, 0.0}));
  EXPECT_NEAR(d.time_s, 0.1, 1e-12);
}

TEST(DescribeScene, RejectsMismatchedInputs) {
  const Scenario s = three_tracks();
  const std::vector<std::string> two = {"a", "b"};
  EXPECT_THROW(describe_scene(s, state_of(s, 0), two, 0), Error);
  EnvState short_state = state_of(s, 0);
  short_state.agents.pop_back();
  EXPECT_THROW(describe_scene(s, short_state, {}, 0), Error);
  EXPECT_THROW(describe_scene(s, state_of(s, 0), {}, 3), Error);
  const SceneDrawing d = describe_scene(s, state_of(s, 0), {}, -1);
  EXPECT_EQ(d.agents[0].role, "unknown");
  EXPECT_FALSE(d.ego_position_m.has_value());
}

TEST(DescribeLogStep, DrawsValidTracksAsLogReplay) {
  const Scenario s = three_tracks();
  const SceneDrawing d = describe_log_step(s, 2);
  ASSERT_EQ(d.agents.size(), 2u) << "track 11 is invalid at step 2";
  EXPECT_EQ(d.agents.back().track_id, 10);
  EXPECT_TRUE(d.agents.back().is_ego);
  EXPECT_EQ(d.agents[0].role, "log_replay");
  EXPECT_NEAR(d.agents[0].box.cos_heading, std::cos(1.0), 1e-12);
  EXPECT_THROW(describe_log_step(s, 3), Error);
  EXPECT_THROW(describe_log_step(s, -1), Error);
}

// Two lights: one observed over the whole log, one whose state vector stops after step 0.
Scenario with_lights() {
  Scenario s = three_tracks();
  s.traffic_lights.push_back({21, {5.0, 1.0}, {SignalState::kGo, SignalState::kCaution, SignalState::kStop}});
  s.traffic_lights.push_back({22, {6.0, -1.0}, {SignalState::kArrowGo}});
  return s;
}

TEST(TrafficLightsAt, StateAtTheStepAndUnknownPastTheVector) {
  const Scenario s = with_lights();
  const auto at1 = traffic_lights_at(s, 1);
  ASSERT_EQ(at1.size(), 2u);
  EXPECT_EQ(at1[0].lane_id, 21);
  EXPECT_EQ(at1[0].stop_point_m, (Vec2{5.0, 1.0}));
  EXPECT_EQ(at1[0].state, SignalState::kCaution);
  EXPECT_EQ(at1[1].state, SignalState::kUnknown) << "past the end of its states";
  EXPECT_EQ(traffic_lights_at(s, 0)[1].state, SignalState::kArrowGo);
  for (int step : {-1, 3, 1000})
    for (const TrafficLightDrawing& l : traffic_lights_at(s, step)) EXPECT_EQ(l.state, SignalState::kUnknown) << step;
  EXPECT_TRUE(traffic_lights_at(three_tracks(), 0).empty());
}

TEST(DescribeScene, CarriesTrafficLightsAtTheStateStep) {
  const Scenario s = with_lights();
  const SceneDrawing d = describe_scene(s, state_of(s, 2), {}, 0);
  ASSERT_EQ(d.traffic_lights.size(), 2u);
  EXPECT_EQ(d.traffic_lights[0].state, SignalState::kStop);
  EXPECT_EQ(d.traffic_lights[1].state, SignalState::kUnknown);
  // An episode running past the log keeps drawing (its lights unknown), never throws.
  EnvState late = state_of(s, 2);
  late.step = 50;
  EXPECT_EQ(describe_scene(s, late, {}, 0).traffic_lights[0].state, SignalState::kUnknown);
}

TEST(DescribeLogStep, CarriesTrafficLightsAtTheStep) {
  const Scenario s = with_lights();
  const SceneDrawing d = describe_log_step(s, 0);
  ASSERT_EQ(d.traffic_lights.size(), 2u);
  EXPECT_EQ(d.traffic_lights[0].state, SignalState::kGo);
  EXPECT_EQ(d.traffic_lights[1].state, SignalState::kArrowGo);
  EXPECT_EQ(describe_log_step(s, 1).traffic_lights[0].state, SignalState::kCaution);
}

TEST(LogFutureOverlay, SkipsInvalidStepsAndStopsAtCount) {
  const Scenario s = three_tracks();
  const TrajectoryOverlay o = log_future_overlay(s, 1, 0, 10);
  EXPECT_EQ(o.kind, OverlayKind::kGroundTruth);
  EXPECT_EQ(o.track_id, 11);
  EXPECT_EQ(o.points_m.size(), 2u);
  EXPECT_EQ(log_future_overlay(s, 0, 1, 1).points_m.size(), 1u);
}

TEST(RgbImage, PixelIsRowMajorFromTheTop) {
  RgbImage img{2, 2, {0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
  EXPECT_EQ(img.pixel(0, 1), 0x010203u);
  EXPECT_EQ(img.pixel(1, 0), 0x040506u);
  EXPECT_THROW(img.pixel(2, 0), ContractError);
}

}  // namespace
}  // namespace imapsim
