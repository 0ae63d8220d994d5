#include "env/observation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "env/step.h"
#include "tests/support/scene_builder.h"

namespace imapsim {
namespace {

using testing::busy_road_scenario;

TEST(Observation, SelfAndNearestAgentsInTheAgentFrame) {
  Scenario s = busy_road_scenario(6);
  ObservationConfig c;
  c.max_agents = 3;
  c.max_road_points = 0;
  ObservationBuilder builder(s, c);
  EnvState st = log_state(s, 10);
  // Turn the ego to face +y: the agent ahead on its lane (+x) must then appear on its right (-y).
  st.agents[0] = AgentState::from_pose({0, 0}, M_PI / 2, 10.0);
  std::vector<float> obs(c.size());
  ObservationScratch scratch;
  builder.build(st, 0, {}, obs, scratch);
  EXPECT_FLOAT_EQ(obs[0], 10.0f);   // speed
  EXPECT_FLOAT_EQ(obs[1], 4.8f);    // length
  EXPECT_FLOAT_EQ(obs[3], 1.0f);    // vehicle one-hot
  const float* a = obs.data() + kSelfFeatures;
  // Nearest: id 10 at (12, 3.7) d=12.56 and id 11 at (-12, 0) d=12: id 11 first.
  EXPECT_NEAR(a[0], 0.0, 1e-5);     // (-12, 0) rotated by -90 deg: (0, 12)
  EXPECT_NEAR(a[1], 12.0, 1e-5);
  EXPECT_NEAR(a[2], 0.0, 1e-6);     // cos(dphi) with dphi = -90 deg
  EXPECT_NEAR(a[3], -1.0, 1e-6);
  EXPECT_FLOAT_EQ(a[8 + kNumAgentTypes], 1.0f);  // present flag
  const float* b = a + kAgentFeatures;
  EXPECT_NEAR(b[0], 3.7, 1e-5);
  EXPECT_NEAR(b[1], -12.0, 1e-5);
  EXPECT_FLOAT_EQ(a[2 * kAgentFeatures + 8 + kNumAgentTypes], 1.0f);
}

TEST(Observation, MissingEntriesAreZeroAndEverythingIsInsideTheSpace) {
  Scenario s = busy_road_scenario(1);
  ObservationConfig c;
  ObservationBuilder builder(s, c);
  const EnvState st = log_state(s, 10);
  std::vector<float> obs(c.size());
  ObservationScratch scratch;
  builder.build(st, 0, {}, obs, scratch);
  const float* slot2 = obs.data() + kSelfFeatures + kAgentFeatures;
  for (int k = 0; k < kAgentFeatures; ++k) EXPECT_EQ(slot2[k], 0.0f);
  EXPECT_TRUE(observation_space(c).contains(obs));
}

TEST(Observation, RoadPointsWithinRadiusOnly) {
  Scenario s = busy_road_scenario(0);
  ObservationConfig c;
  c.max_agents = 0;
  c.road_radius_m = 10.0;
  c.max_road_points = 1000;
  ObservationBuilder builder(s, c);
  const EnvState st = log_state(s, 10);
  std::vector<float> obs(c.size());
  ObservationScratch scratch;
  builder.build(st, 0, {}, obs, scratch);
  int count = 0, lanes = 0;
  for (int k = 0; k < c.max_road_points; ++k) {
    const float* p = obs.data() + kSelfFeatures + k * kRoadFeatures;
    if (p[4 + kNumRoadTypes] == 0.0f) continue;
    ++count;
    EXPECT_LE(std::hypot(p[0], p[1]), 10.0 + 1e-4);
    EXPECT_NEAR(p[2], 1.0, 1e-6);  // every polyline runs along +x
    lanes += p[4 + static_cast<int>(RoadType::kLane)] == 1.0f;
  }
  // Points every 2 m: lane y=0 gives 11 points within 10 m, lane y=3.7 gives 9, edge y=-1.85 gives 9,
  // edge y=5.55 gives 9 (|x| <= 8.4).
  EXPECT_EQ(lanes, 20);
  EXPECT_EQ(count, 38);
}

TEST(Observation, KeepsTheNearestRoadPointsWhenThereAreMore) {
  Scenario s = busy_road_scenario(0);
  ObservationConfig c;
  c.max_agents = 0;
  c.max_road_points = 5;
  ObservationBuilder builder(s, c);
  const EnvState st = log_state(s, 10);
  std::vector<float> obs(c.size());
  ObservationScratch scratch;
  builder.build(st, 0, {}, obs, scratch);
  for (int k = 0; k < 5; ++k) {
    const float* p = obs.data() + kSelfFeatures + k * kRoadFeatures;
    EXPECT_EQ(p[4 + kNumRoadTypes], 1.0f);
    EXPECT_LE(std::hypot(p[0], p[1]), 2.73);  // lane x = 0, +-2 (<= 2 m), edge (0, -1.85), (+-2, -1.85)
  }
}

TEST(Observation, ActionSpaceMatchesTheBounds) {
  DynamicsConfig d;
  const BoxSpace a = action_space(d);
  EXPECT_EQ(a.shape, (std::vector<int>{2}));
  EXPECT_EQ(a.low, (std::vector<float>{-5.0f, -1.0f}));
  EXPECT_EQ(a.high, (std::vector<float>{5.0f, 1.0f}));
  const std::vector<float> nan{NAN, 0.0f};
  EXPECT_FALSE(a.contains(nan));
}

}  // namespace
}  // namespace imapsim
