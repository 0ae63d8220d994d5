// Episode-level properties on real WOMD scenes: log replay reproduces the log and only its
// recorded collisions; events and metrics do not depend on where the scene sits in the world.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "env/collision/collision_checker.h"
#include "env/env.h"
#include "env/io/scenario_loader.h"
#include "env/step.h"
#include "tests/support/state_hash.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> val_scenes(std::size_t count) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(testing::shared_data_dir() / "womd" / "val")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<fs::path> picked;
  for (const auto& f : files) {
    if (picked.size() == count) break;
    if (load_scenario(f).num_steps == 91) picked.push_back(f);
  }
  return picked;
}

// Collisions of the recorded boxes, computed directly (no Env): pairs by track id.
std::set<std::pair<std::int64_t, std::int64_t>> recorded_collisions(const Scenario& s, int first, int last) {
  std::set<std::pair<std::int64_t, std::int64_t>> pairs;
  for (int k = first; k <= last; ++k)
    for (std::size_t i = 0; i < s.tracks.size(); ++i)
      for (std::size_t j = i + 1; j < s.tracks.size(); ++j) {
        if (!s.tracks[i].valid_at(k) || !s.tracks[j].valid_at(k)) continue;
        const OrientedBox a = agent_box(s, static_cast<int>(i), logged_agent_state(s, static_cast<int>(i), k));
        const OrientedBox b = agent_box(s, static_cast<int>(j), logged_agent_state(s, static_cast<int>(j), k));
        if (boxes_overlap(a, b)) pairs.insert(std::minmax(s.tracks[i].id, s.tracks[j].id));
      }
  return pairs;
}

TEST(EnvEpisode, LogReplayReproducesTheLogAndOnlyItsCollisions) {
  int scenes_with_collisions = 0;
  for (const fs::path& file : val_scenes(8)) {
    SCOPED_TRACE(file.string());
    EnvConfig config = EnvConfig::for_data_file(file.string());
    config.episode_steps = 80;
    config.agents.others_radius_m = 1e9;  // evaluate every vehicle
    Env env(load_scene_model(config));
    env.reset(0);
    EXPECT_TRUE(env.agents().empty());  // nothing is simulated
    while (!env.done()) env.step({});
    const EpisodeMetrics m = env.metrics();
    EXPECT_EQ(m.steps, 80);
    EXPECT_EQ(m.ade_ego, 0.0);
    EXPECT_EQ(m.fde_ego, 0.0);
    ASSERT_GT(m.others, 0);
    EXPECT_EQ(m.ade_others, 0.0);
    EXPECT_EQ(m.fde_others, 0.0);
    EXPECT_EQ(m.collisions_involving_simulated, 0);
    const auto expected = recorded_collisions(env.scenario(), 11, 90);
    const std::set<std::pair<std::int64_t, std::int64_t>> got(m.collision_pair_ids.begin(), m.collision_pair_ids.end());
    EXPECT_EQ(got, expected);
    scenes_with_collisions += !expected.empty();
  }
  RecordProperty("scenes_with_recorded_collisions", scenes_with_collisions);
}

// Same actions in the same scene placed elsewhere in the world: same events, same metrics.
TEST(EnvEpisode, EventsAndMetricsAreInvariantToTranslationAndRotation) {
  const fs::path file = val_scenes(1).front();
  Scenario original = load_scenario(file);
  Scenario moved = original;
  transform_scenario(moved, Se2{0.7, {8000.0, -3000.0}});
  for (bool recenter : {false, true}) {
    SCOPED_TRACE(recenter ? "recentred" : "world frame");
    EnvConfig config;
    config.name = "invariance";
    config.recenter = recenter;
    config.episode_steps = 60;
    config.agents.ego.name = "driver";
    config.agents.others.name = "driver";
    config.termination.on_collision = false;
    Env a(config, original), b(config, moved);
    a.reset(0);
    b.reset(0);
    ASSERT_EQ(a.agents(), b.agents());
    ASSERT_GE(a.agents().size(), 2u);
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> accel(-3, 3), yaw(-0.3, 0.3);
    while (!a.done()) {
      AgentMap<Action> actions;
      for (AgentId id : a.agents()) actions[id] = Action{accel(rng), yaw(rng)};
      const StepResult ra = a.step(actions), rb = b.step(actions);
      ASSERT_EQ(a.state().collision_pairs, b.state().collision_pairs) << "step " << a.state().step;
      ASSERT_EQ(a.state().offroad, b.state().offroad) << "step " << a.state().step;
      for (const auto& [id, r] : ra.rewards) EXPECT_NEAR(r, rb.rewards.at(id), 1e-6);
    }
    const EpisodeMetrics ma = a.metrics(), mb = b.metrics();
    EXPECT_NEAR(ma.ade_ego, mb.ade_ego, 1e-6);
    EXPECT_NEAR(ma.fde_ego, mb.fde_ego, 1e-6);
    EXPECT_NEAR(ma.ade_others, mb.ade_others, 1e-6);
    EXPECT_NEAR(ma.fde_others, mb.fde_others, 1e-6);
    EXPECT_NEAR(ma.min_distance_ego_m, mb.min_distance_ego_m, 1e-5);
    EXPECT_EQ(ma.collision_pair_ids, mb.collision_pair_ids);
    EXPECT_EQ(ma.offroad, mb.offroad);
    EXPECT_GT(ma.ade_others, 0.5);  // the random actions did move the agents off their logs
  }
}

// A few hundred steps over several episodes: two instances agree bit for bit at every step.
TEST(EnvEpisode, DeterministicOverSeveralEpisodes) {
  const fs::path file = val_scenes(1).front();
  EnvConfig config = EnvConfig::for_data_file(file.string());
  config.agents.ego.name = "driver";
  config.agents.others.name = "driver";
  Env a(load_scene_model(config)), b(load_scene_model(config));
  int steps = 0;
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    ResetOptions options;
    options.initial_position_noise_m = 0.3;
    EXPECT_EQ(testing::hash_observations(a.reset(seed, options).observations),
              testing::hash_observations(b.reset(seed, options).observations));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-2, 2);
    while (!a.done()) {
      AgentMap<Action> actions;
      for (AgentId id : a.agents()) actions[id] = Action{u(rng), 0.1 * u(rng)};
      const StepResult ra = a.step(actions), rb = b.step(actions);
      ASSERT_EQ(testing::hash_step(ra), testing::hash_step(rb)) << "seed " << seed << " step " << steps;
      ASSERT_EQ(testing::hash_state(a.state()), testing::hash_state(b.state()));
      ++steps;
    }
    EXPECT_TRUE(b.done());
  }
  EXPECT_GE(steps, 200);
}

}  // namespace
}  // namespace imapsim
