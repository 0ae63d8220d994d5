#include "env/observation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "env/core/error.h"
#include "env/io/scenario_loader.h"
#include "env/step.h"
#include "tests/support/scene_builder.h"
#include "tests/support/test_data.h"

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

// The road section written the slow, obvious way: every road point within the radius, its
// features in double precision through the agent frame, the nearest `keep` by (float squared
// distance). Rows are returned sorted, with their float squared distances.
struct ReferenceRow {
  float d2;
  std::array<float, kRoadFeatures> row;
};
std::vector<ReferenceRow> reference_road_rows(const Scenario& s, const AgentState& me, const ObservationConfig& c) {
  std::vector<ReferenceRow> rows;
  const double cs = me.cos_heading, sn = me.sin_heading, rr = c.road_radius_m;
  for (const auto& line : s.road_graph.polylines()) {
    const auto& pts = line.points_m;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double dx = pts[i].x - me.x_m, dy = pts[i].y - me.y_m;
      const auto d2 = static_cast<float>(dx * dx + dy * dy);
      if (d2 > static_cast<float>(rr * rr)) continue;
      Vec2 dir{0, 0};
      if (pts.size() > 1) {
        const Vec2 d = i + 1 < pts.size() ? pts[i + 1] - pts[i] : pts[i] - pts[i - 1];
        if (d.norm() > 0) dir = (1.0 / d.norm()) * d;
      }
      ReferenceRow r{d2, {}};
      r.row[0] = std::clamp(static_cast<float>(cs * dx + sn * dy), static_cast<float>(-rr), static_cast<float>(rr));
      r.row[1] = std::clamp(static_cast<float>(-sn * dx + cs * dy), static_cast<float>(-rr), static_cast<float>(rr));
      r.row[2] = std::clamp(static_cast<float>(cs * dir.x + sn * dir.y), -1.0f, 1.0f);
      r.row[3] = std::clamp(static_cast<float>(-sn * dir.x + cs * dir.y), -1.0f, 1.0f);
      r.row[4 + static_cast<int>(line.type)] = 1.0f;
      r.row[4 + kNumRoadTypes] = 1.0f;
      rows.push_back(r);
    }
  }
  std::sort(rows.begin(), rows.end(), [](const ReferenceRow& a, const ReferenceRow& b) {
    return a.d2 != b.d2 ? a.d2 < b.d2 : a.row < b.row;
  });
  if (rows.size() > static_cast<std::size_t>(c.max_road_points)) rows.resize(c.max_road_points);
  return rows;
}

// The builder's road rows equal the reference's bit for bit, as sets: rows nearer than the last
// kept distance exactly; at that distance (a tie the builder breaks by its own point order) the
// count.
void expect_road_rows_match(const std::vector<float>& obs, const std::vector<ReferenceRow>& want,
                            const ObservationConfig& c, const std::string& where) {
  const float* road = obs.data() + kSelfFeatures + c.max_agents * kAgentFeatures;
  std::vector<std::array<float, kRoadFeatures>> got;
  for (int k = 0; k < c.max_road_points; ++k) {
    std::array<float, kRoadFeatures> row;
    std::memcpy(row.data(), road + k * kRoadFeatures, sizeof row);
    if (row[4 + kNumRoadTypes] == 1.0f) got.push_back(row);
    else EXPECT_EQ(row, (std::array<float, kRoadFeatures>{})) << where << ": padding row " << k;
  }
  ASSERT_EQ(got.size(), want.size()) << where;
  if (want.empty()) return;
  std::sort(got.begin(), got.end());
  const float last = want.back().d2;
  for (const auto& r : want)
    if (r.d2 < last)
      EXPECT_TRUE(std::binary_search(got.begin(), got.end(), r.row))
          << where << ": the row at (" << r.row[0] << ", " << r.row[1] << ") is missing";
}

// The builder bounds each query by the agent's last one (kept in the scratch); whatever the
// scratch remembers, the road points must stay exactly the nearest ones. Two builders with
// different point budgets share one scratch, so each finds a bound made for the other (too small
// for the larger budget: the query must notice and widen). The observation must equal one built
// with a fresh scratch, bit for bit.
TEST(Observation, RoadPointsAreExactlyTheNearestOnARealSceneAsTheAgentMoves) {
  const Scenario s = load_scenario(testing::source_dir() / "scenarios/womd/tfrecord-00132-of-00150_246.json.gz");
  std::vector<ObservationConfig> configs(2);
  configs[0].max_road_points = 1000;
  configs[1].max_road_points = 150;
  std::vector<ObservationBuilder> builders;
  for (auto& c : configs) {
    c.max_agents = 0;
    builders.emplace_back(s, c);
  }
  EnvState st = log_state(s, 10);
  const int i = s.ego_index;
  ObservationScratch shared;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> step(-3.0, 3.0), turn(-0.3, 0.3);
  for (int t = 0; t < 80; ++t) {
    AgentState& me = st.agents[i];
    // Small moves like a vehicle's, and at t = 30 and 60 a jump of 150 m.
    me.x_m += step(rng) + ((t == 30 || t == 60) ? 150.0 : 0.0);
    me.y_m += step(rng);
    const double h = std::atan2(me.sin_heading, me.cos_heading) + turn(rng);
    me.cos_heading = std::cos(h);
    me.sin_heading = std::sin(h);
    const int b = (t / 3) % 2;  // a few steps on one budget, then on the other
    const ObservationConfig& c = configs[b];
    std::vector<float> obs(c.size()), fresh(c.size());
    builders[b].build(st, i, {}, obs, shared);
    const std::string where = "budget " + std::to_string(c.max_road_points) + ", t " + std::to_string(t);
    expect_road_rows_match(obs, reference_road_rows(s, me, c), c, where);
    ObservationScratch none;
    builders[b].build(st, i, {}, fresh, none);
    // Not only the same points: the same observation, bit for bit (the order must not depend on
    // the bound the scratch supplied).
    EXPECT_EQ(obs, fresh) << where << ": the shared scratch changed the observation";
  }
}

// Every vector version of the kernels this CPU runs (observation_kernels.h) must give the
// portable loops' observations bit for bit: every agent of a real scene, moving and turning, with
// both a full and a small road budget (the small one makes the scan prune and select), each
// version with its own scratch. Versions the CPU lacks must be refused, not run.
TEST(Observation, VectorKernelsEqualThePortableOnesBitForBit) {
  using observation_kernels::Isa;
  const Scenario s = load_scenario(testing::source_dir() / "scenarios/womd/tfrecord-00132-of-00150_246.json.gz");
  int versions = 0;
  for (const Isa isa : {Isa::kAvx2, Isa::kAvx512}) {
    const std::string name = observation_kernels::isa_name(isa);
    if (!observation_kernels::cpu_runs(isa)) {
      ObservationBuilder builder(s, ObservationConfig{});
      EXPECT_THROW(builder.set_kernels(isa), Error) << name;
      continue;
    }
    ++versions;
    for (const int budget : {1000, 37}) {
      ObservationConfig c;
      c.max_road_points = budget;
      ObservationBuilder portable(s, c), wide(s, c);
      portable.set_kernels(Isa::kPortable);
      wide.set_kernels(isa);
      ObservationScratch portable_scratch, wide_scratch;
      EnvState st = log_state(s, 10);
      std::mt19937_64 rng(3);
      std::uniform_real_distribution<double> step(-2.0, 2.0), turn(-0.2, 0.2);
      std::vector<float> a(c.size()), b(c.size());
      int compared = 0;
      for (int t = 0; t < 30; ++t) {
        for (std::size_t i = 0; i < st.agents.size(); ++i) {
          if (!st.present[i]) continue;
          AgentState& me = st.agents[i];
          me.x_m += step(rng), me.y_m += step(rng);
          const double h = std::atan2(me.sin_heading, me.cos_heading) + turn(rng);
          me.cos_heading = std::cos(h), me.sin_heading = std::sin(h);
        }
        for (std::size_t i = 0; i < st.agents.size(); ++i) {
          if (!st.present[i]) continue;
          portable.build(st, static_cast<int>(i), {}, a, portable_scratch);
          wide.build(st, static_cast<int>(i), {}, b, wide_scratch);
          ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0)
              << name << ", budget " << budget << ", step " << t << ", agent " << i << ": the observations differ";
          ++compared;
        }
      }
      EXPECT_GE(compared, 200) << name;
    }
  }
  // The builder starts on the default version.
  EXPECT_EQ(ObservationBuilder(s, ObservationConfig{}).kernels(), observation_kernels::default_isa());
  std::printf("compared %d vector version(s) with the portable kernels\n", versions);
}

// The default kernels: AVX2 where the CPU runs it, else portable; IMAPSIM_KERNELS overrides
// (tests/env/CMakeLists.txt runs this test once more with IMAPSIM_KERNELS=portable).
TEST(Observation, DefaultKernelsFollowTheCpuAndImapsimKernels) {
  using observation_kernels::Isa;
  const char* want = std::getenv("IMAPSIM_KERNELS");
  if (want && *want) {
    EXPECT_STREQ(observation_kernels::isa_name(observation_kernels::default_isa()), want);
  } else {
    EXPECT_EQ(observation_kernels::default_isa(), observation_kernels::cpu_runs(Isa::kAvx2) ? Isa::kAvx2 : Isa::kPortable);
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
