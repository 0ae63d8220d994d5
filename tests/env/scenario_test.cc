#include "env/scenario.h"

#include <gtest/gtest.h>

#include "env/core/error.h"

namespace imapsim {
namespace {

Track make_track(std::int64_t id, AgentType type, Vec2 p, int steps, bool valid = true) {
  Track t;
  t.id = id;
  t.type = type;
  t.length_m = 4.5;
  t.width_m = 2.0;
  t.position_m.assign(steps, p);
  t.velocity_mps.assign(steps, {1.0, 0.0});
  t.heading_rad.assign(steps, 0.0);
  t.valid.assign(steps, valid ? 1 : 0);
  return t;
}

Scenario make_scenario() {
  Scenario s;
  s.source = "inline";
  s.num_steps = 20;
  s.tracks.push_back(make_track(5, AgentType::kVehicle, {0, 0}, 20));
  s.tracks.push_back(make_track(6, AgentType::kVehicle, {10, 0}, 20));
  s.tracks.push_back(make_track(7, AgentType::kVehicle, {100, 0}, 20));
  s.tracks.push_back(make_track(8, AgentType::kPedestrian, {12, 0}, 20));
  return s;
}

TEST(Scenario, EgoFromMetadataWhenPresent) {
  Scenario s = make_scenario();
  s.metadata.sdc_track_index = 2;
  choose_ego(s);
  EXPECT_EQ(s.ego_index, 2);
  EXPECT_EQ(s.ego_rule, EgoRule::kSdcTrackIndex);
}

TEST(Scenario, EgoNearestToVehicleCentroidWhenAbsent) {
  Scenario s = make_scenario();
  choose_ego(s);  // vehicle centroid x = 110/3 = 36.7: nearest vehicle is id 6 (x = 10)
  EXPECT_EQ(s.ego_index, 1);
  EXPECT_EQ(s.ego_rule, EgoRule::kNearestToCentroid);
}

TEST(Scenario, EgoRulePrefersVehiclesValidOverTheWholeWindow) {
  Scenario s = make_scenario();
  s.tracks[1].valid[15] = 0;  // id 6 drops out later: id 5 (x=0) is next nearest
  choose_ego(s);
  EXPECT_EQ(s.ego_index, 0);
}

TEST(Scenario, BadSdcIndexIsAnErrorNamingTheSource) {
  Scenario s = make_scenario();
  s.metadata.sdc_track_index = 9;
  try {
    choose_ego(s);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("inline"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("sdc_track_index"), std::string::npos);
  }
}

TEST(Scenario, TransformLeavesInvalidSamplesAlone) {
  Scenario s = make_scenario();
  s.tracks[0].valid[3] = 0;
  s.tracks[0].position_m[3] = {-10000, -10000};
  transform_scenario(s, Se2{0.5, {100, 200}});
  EXPECT_EQ(s.tracks[0].position_m[3], (Vec2{-10000, -10000}));
  EXPECT_NE(s.tracks[0].position_m[2], (Vec2{0, 0}));
}

TEST(Scenario, EgoFrameMapsEgoToOrigin) {
  Scenario s = make_scenario();
  s.tracks[0].position_m[10] = {3, 4};
  s.tracks[0].heading_rad[10] = 1.2;
  s.metadata.sdc_track_index = 0;
  choose_ego(s);
  const Se2 f = ego_frame(s, 10);
  const Vec2 o = f.apply({3, 4});
  EXPECT_NEAR(o.x, 0, 1e-12);
  EXPECT_NEAR(o.y, 0, 1e-12);
  const Vec2 ahead = f.apply({3 + std::cos(1.2), 4 + std::sin(1.2)});
  EXPECT_NEAR(ahead.x, 1, 1e-12);
  EXPECT_NEAR(ahead.y, 0, 1e-12);
  const Vec2 back = f.inverse().apply(o);
  EXPECT_NEAR(back.x, 3, 1e-12);
  EXPECT_NEAR(back.y, 4, 1e-12);
}

TEST(Scenario, TypeNamesRoundTrip) {
  for (int i = 0; i < kNumAgentTypes; ++i) {
    const auto t = static_cast<AgentType>(i);
    EXPECT_EQ(parse_agent_type(to_string(t)), t);
  }
  EXPECT_FALSE(parse_agent_type("truck").has_value());
  EXPECT_EQ(parse_signal_state("arrow_go"), SignalState::kArrowGo);
}

}  // namespace
}  // namespace imapsim
