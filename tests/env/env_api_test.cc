// Our port of Gymnasium's check_env and PettingZoo's parallel_api_test (DESIGN.md section 8),
// run on a synthetic scene and on every scenario YAML in scenarios/.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "env/core/error.h"
#include "env/env.h"
#include "tests/support/scene_builder.h"
#include "tests/support/synthetic_config.h"
#include "tests/support/state_hash.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

// Random actions for the live agents, 20% beyond the bounds so that clipping is exercised.
AgentMap<Action> random_actions(const Env& env, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> accel(-6.0, 6.0), yaw(-1.2, 1.2);
  AgentMap<Action> actions;
  for (AgentId id : env.agents()) actions[id] = Action{accel(rng), yaw(rng)};
  return actions;
}

void check_observations(const Env& env, const AgentMap<Observation>& obs) {
  for (const auto& [id, o] : obs) {
    const BoxSpace& space = env.observation_space(id);
    ASSERT_EQ(static_cast<int>(o.size()), space.shape[0]) << "agent " << id;
    EXPECT_STREQ(space.dtype, "float32");
    for (float v : o) ASSERT_TRUE(std::isfinite(v)) << "agent " << id;
    EXPECT_TRUE(space.contains(o)) << "agent " << id << " observation outside its space";
  }
}

std::vector<AgentId> keys_of(const auto& map) {
  std::vector<AgentId> keys;
  for (const auto& kv : map) keys.push_back(kv.first);
  return keys;
}

// The whole parallel API contract on one env; returns the episode's per-step hashes.
std::vector<std::uint64_t> check_parallel_api(Env& env, std::uint64_t seed) {
  std::vector<std::uint64_t> hashes;
  const ResetResult r = env.reset(seed);
  EXPECT_EQ(keys_of(r.observations), env.agents());
  EXPECT_EQ(keys_of(r.infos), env.agents());
  check_observations(env, r.observations);
  const std::set<AgentId> possible(env.possible_agents().begin(), env.possible_agents().end());
  std::set<AgentId> finished;
  std::mt19937_64 rng(seed);
  hashes.push_back(testing::hash_observations(r.observations));
  while (!env.done()) {
    for (AgentId id : env.agents()) {
      EXPECT_TRUE(possible.count(id)) << "live agent " << id << " not in possible_agents";
      EXPECT_FALSE(finished.count(id)) << "agent " << id << " came back after finishing";
      EXPECT_EQ(&env.observation_space(id), &env.observation_space(env.agents().front()));
      EXPECT_EQ(&env.action_space(id), &env.action_space(id));
    }
    const std::vector<AgentId> live = env.agents();
    const AgentMap<Action> actions = random_actions(env, rng);
    const StepResult s = env.step(actions);
    EXPECT_EQ(keys_of(s.observations), live);
    EXPECT_EQ(keys_of(s.rewards), live);
    EXPECT_EQ(keys_of(s.terminated), live);
    EXPECT_EQ(keys_of(s.truncated), live);
    EXPECT_EQ(keys_of(s.infos), live);
    check_observations(env, s.observations);
    for (AgentId id : live) {
      EXPECT_TRUE(std::isfinite(s.rewards.at(id)));
      const Action& asked = actions.at(id);
      const AgentInfo& info = s.infos.at(id);
      const bool out_of_range = std::abs(asked.accel_mps2) > 5.0 || std::abs(asked.yaw_rate_radps) > 1.0;
      EXPECT_EQ(info.action_clipped, out_of_range);
      EXPECT_LE(std::abs(info.applied_action.accel_mps2), 5.0);
      EXPECT_LE(std::abs(info.applied_action.yaw_rate_radps), 1.0);
      if (s.terminated.at(id) || s.truncated.at(id)) {
        finished.insert(id);
        EXPECT_FALSE(info.end_reason.empty());
      }
    }
    hashes.push_back(testing::hash_step(s) ^ testing::hash_state(env.state()));
  }
  EXPECT_THROW(env.step({}), Error);  // after the end
  return hashes;
}

Env synthetic_env(int others = 6) { return Env(testing::synthetic_env_config(), testing::busy_road_scenario(others)); }

TEST(EnvApi, SyntheticSceneFollowsTheParallelApi) {
  Env env = synthetic_env();
  EXPECT_EQ(env.possible_agents().size(), 7u);
  check_parallel_api(env, 3);
}

TEST(EnvApi, StepAndStateBeforeResetAreErrors) {
  Env env = synthetic_env();
  EXPECT_THROW(env.step({}), Error);
  EXPECT_THROW(env.state(), Error);
  EXPECT_THROW(env.view(), Error);
  EXPECT_TRUE(env.done());
}

TEST(EnvApi, CloseTwiceIsHarmless) {
  Env env = synthetic_env();
  env.reset(1);
  env.close();
  EXPECT_NO_THROW(env.close());
  EXPECT_THROW(env.step({}), Error);
}

std::string step_error(Env& env, const AgentMap<Action>& actions) {
  try {
    env.step(actions);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(EnvApi, BadActionsNameTheAgent) {
  Env env = synthetic_env(2);
  env.reset(0);
  AgentMap<Action> ok;
  for (AgentId id : env.agents()) ok[id] = Action{};
  AgentMap<Action> unknown = ok;
  unknown[999] = Action{};
  EXPECT_NE(step_error(env, unknown).find("unknown agent id 999"), std::string::npos);
  AgentMap<Action> missing = ok;
  missing.erase(10);
  EXPECT_NE(step_error(env, missing).find("no action for live agent 10"), std::string::npos);
  AgentMap<Action> nan = ok;
  nan[11] = Action{NAN, 0.0};
  EXPECT_NE(step_error(env, nan).find("agent 11 has a non-finite action"), std::string::npos);
  AgentMap<Action> inf = ok;
  inf[1] = Action{0.0, INFINITY};
  EXPECT_NE(step_error(env, inf).find("agent 1 has a non-finite action"), std::string::npos);
  // A rejected step changes nothing: the same env still steps.
  EXPECT_EQ(env.state().step, 10);
  EXPECT_NO_THROW(env.step(ok));
  EXPECT_EQ(env.state().step, 11);
}

TEST(EnvApi, ResetWithTheSameSeedIsIdenticalAndSeedsDiffer) {
  Env env = synthetic_env();
  const auto a = env.reset(5).observations;
  const auto rng_a = env.rng()();
  const auto b = env.reset(5).observations;
  const auto rng_b = env.rng()();
  EXPECT_EQ(testing::hash_observations(a), testing::hash_observations(b));
  EXPECT_EQ(rng_a, rng_b);
  env.reset(6);
  EXPECT_NE(env.rng()(), rng_a);
  ResetOptions noisy;
  noisy.initial_position_noise_m = 0.5;
  const auto c = env.reset(7, noisy).observations;
  const auto d = env.reset(8, noisy).observations;
  EXPECT_NE(testing::hash_observations(c), testing::hash_observations(d));
  EXPECT_EQ(testing::hash_observations(c), testing::hash_observations(env.reset(7, noisy).observations));
}

TEST(EnvApi, TwoInstancesWithTheSameSeedAreBitIdenticalAtEveryStep) {
  Env a = synthetic_env(), b = synthetic_env();
  const auto ha = check_parallel_api(a, 11);
  const auto hb = check_parallel_api(b, 11);
  ASSERT_EQ(ha.size(), hb.size());
  for (std::size_t k = 0; k < ha.size(); ++k) EXPECT_EQ(ha[k], hb[k]) << "step " << k;
  Env c = synthetic_env();
  EXPECT_NE(check_parallel_api(c, 12), ha);  // other random actions, other episode
}

// step(actions, out) reuses out's buffers: it must return exactly what step(actions) returns,
// drop the entries of agents that finished (and anything else `out` held), and keep returning
// it as agents leave. Random actions on the busy road end some agents early (collisions).
TEST(EnvApi, StepIntoAReusedResultEqualsANewResult) {
  Env a = synthetic_env(8), b = synthetic_env(8);
  a.reset(5);
  b.reset(5);
  StepResult reused;
  reused.observations[999999] = Observation(3, 1.0f);  // a stale entry of no agent
  reused.infos[999999].collided_with = {1, 2};
  std::mt19937_64 rng(5);
  int steps = 0;
  std::size_t fewest_live = a.agents().size();
  while (!a.done()) {
    const AgentMap<Action> actions = random_actions(a, rng);
    const StepResult fresh = a.step(actions);
    b.step(actions, reused);
    ASSERT_EQ(keys_of(reused.observations), keys_of(fresh.observations)) << "step " << steps;
    ASSERT_EQ(keys_of(reused.infos), keys_of(fresh.infos)) << "step " << steps;
    EXPECT_EQ(testing::hash_step(reused), testing::hash_step(fresh)) << "step " << steps;
    for (const auto& [id, info] : fresh.infos) {
      EXPECT_EQ(reused.infos.at(id).collided_with, info.collided_with) << "agent " << id;
      EXPECT_EQ(reused.infos.at(id).end_reason, info.end_reason) << "agent " << id;
    }
    fewest_live = std::min(fewest_live, a.agents().size());
    ++steps;
  }
  EXPECT_TRUE(b.done());
  EXPECT_LT(fewest_live, a.possible_agents().size()) << "no agent finished early: the removal was not exercised";
}

TEST(EnvApi, CollisionTerminatesAndRemovesTheAgent) {
  // Ego at 10 m/s straight into a parked car 8 m ahead on its lane.
  std::vector<Track> tracks{testing::straight_track(1, 0, 0, 10.0), testing::straight_track(2, 8, 0, 0.0)};
  EnvConfig c;
  c.agents.ego.name = "any";
  Env env(c, testing::scenario_with(tracks));
  env.reset(0);
  ASSERT_EQ(env.agents(), (std::vector<AgentId>{1}));
  StepResult s;
  int steps = 0;
  while (!env.done()) {
    s = env.step({{1, Action{}}});
    ++steps;
  }
  EXPECT_TRUE(s.terminated.at(1));
  EXPECT_FALSE(s.truncated.at(1));
  EXPECT_EQ(s.infos.at(1).end_reason, "collision");
  EXPECT_EQ(s.infos.at(1).collided_with, (std::vector<AgentId>{2}));
  EXPECT_LT(s.rewards.at(1), 0.0);
  EXPECT_EQ(steps, 4);  // gap 8 - 4.8 = 3.2 m closes after 0.4 s
  EXPECT_TRUE(env.agents().empty());
  const EpisodeMetrics m = env.metrics();
  EXPECT_EQ(m.collisions, 1);
  EXPECT_TRUE(m.ego_collided);
  EXPECT_EQ(m.collision_pair_ids, (std::vector<std::pair<std::int64_t, std::int64_t>>{{1, 2}}));
}

TEST(EnvApi, TruncatedAtTheTimeLimit) {
  EnvConfig c;
  c.agents.ego.name = "any";
  c.episode_steps = 5;
  Env env(c, testing::busy_road_scenario(0));
  env.reset(0);
  StepResult s;
  for (int k = 0; k < 5; ++k) {
    ASSERT_FALSE(env.done());
    s = env.step({{1, Action{}}});
  }
  EXPECT_TRUE(env.done());
  EXPECT_TRUE(s.truncated.at(1));
  EXPECT_EQ(s.infos.at(1).end_reason, "time_limit");
  EXPECT_EQ(env.state().step, 15);
}

TEST(EnvApi, EveryShippedScenarioFollowsTheParallelApi) {
  const fs::path dir = testing::source_dir() / "scenarios";
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EnvConfig config = EnvConfig::from_file(entry.path());
    config.episode_steps = std::min(config.episode_steps, 30);
    Env env(load_scene_model(config));
    check_parallel_api(env, 1);
    ++checked;
  }
  EXPECT_GE(checked, 1);
}

}  // namespace
}  // namespace imapsim

namespace imapsim {
namespace {

TEST(EnvApi, LidarRangesEndTheObservation) {
  EnvConfig c;
  c.agents.ego.name = "any";
  c.observation.lidar_rays = 4;  // ahead, left, behind, right
  c.observation.lidar_range_m = 30.0;
  c.observation.max_agents = 0;
  c.observation.max_road_points = 0;
  // Ego at the origin on lane y=0 of a two-lane road: edges at y=-1.85 and y=5.55; a car 12 m ahead.
  std::vector<Track> tracks{testing::straight_track(1, 0, 0, 0.0), testing::straight_track(2, 12, 0, 0.0)};
  Env env(c, testing::scenario_with(tracks));
  const auto obs = env.reset(0).observations.at(1);
  ASSERT_EQ(obs.size(), static_cast<std::size_t>(kSelfFeatures + 4));
  const float* r = obs.data() + kSelfFeatures;
  EXPECT_NEAR(r[0], 12.0 - 2.4, 1e-3);  // the other car's rear
  EXPECT_NEAR(r[1], 5.55, 1e-3);        // left road edge
  EXPECT_NEAR(r[2], 30.0, 1e-3);        // nothing behind within range
  EXPECT_NEAR(r[3], 1.85, 1e-3);        // right road edge
}

}  // namespace
}  // namespace imapsim
