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
