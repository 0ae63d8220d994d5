// SceneModel / EnvState / StepWorkspace: environments sharing one compiled scene behave exactly
// like environments with their own, on one thread or several, and evaluate_step depends only on
// (model, state, actions), not on the workspace's history.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

#include "env/collision/collision_checker.h"
#include "env/core/error.h"
#include "env/env.h"
#include "env/scene_model.h"
#include "env/state_hash.h"
#include "env/step.h"
#include "env/step_workspace.h"
#include "tests/support/expect_error.h"
#include "tests/support/scene_builder.h"
#include "tests/support/synthetic_config.h"

namespace imapsim {
namespace {

// The engine tests' synthetic config with every reward term, offroad termination and lidar on.
EnvConfig synthetic_config(int lidar_rays = 16) {
  EnvConfig c = testing::synthetic_env_config();
  c.rewards.action_l2 = -0.01;
  c.rewards.log_divergence = -0.1;
  c.termination.on_offroad = true;
  c.observation.lidar_rays = lidar_rays;
  return c;
}

// Actions that differ per agent and step, some outside the bounds (clipped).
Action wavy_action(AgentId id, int k) {
  return {7.0 * std::sin(0.13 * k + static_cast<double>(id)), 1.4 * std::cos(0.07 * k + 0.5 * static_cast<double>(id))};
}

// Per step: the step result's and the state's fingerprints.
std::vector<std::uint64_t> episode_hashes(Env& env, std::uint64_t seed) {
  ResetOptions options;
  options.initial_position_noise_m = 0.2;
  std::vector<std::uint64_t> hashes{observations_hash(env.reset(seed, options).observations) ^ state_hash(env.state())};
  for (int k = 0; !env.done(); ++k) {
    AgentMap<Action> actions;
    for (AgentId id : env.agents()) actions[id] = wavy_action(id, k);
    hashes.push_back(step_result_hash(env.step(actions)) ^ state_hash(env.state()));
  }
  return hashes;
}

TEST(SceneModel, EnvsSharingOneModelMatchEnvsWithTheirOwn) {
  const auto model = SceneModel::compile(synthetic_config(), testing::busy_road_scenario(8));
  Env a(model), b(model);
  EXPECT_EQ(&a.scenario(), &b.scenario());  // one compiled scene
  // Interleaved steps: any state leaking between a and b through the model would show.
  ResetOptions options;
  options.initial_position_noise_m = 0.2;
  std::vector<std::uint64_t> ha{observations_hash(a.reset(3, options).observations) ^ state_hash(a.state())};
  std::vector<std::uint64_t> hb{observations_hash(b.reset(4, options).observations) ^ state_hash(b.state())};
  for (int k = 0; !a.done() || !b.done(); ++k) {
    for (auto [env, hashes] : {std::pair{&a, &ha}, std::pair{&b, &hb}}) {
      if (env->done()) continue;
      AgentMap<Action> actions;
      for (AgentId id : env->agents()) actions[id] = wavy_action(id, k);
      hashes->push_back(step_result_hash(env->step(actions)) ^ state_hash(env->state()));
    }
  }
  Env own3(synthetic_config(), testing::busy_road_scenario(8)), own4(synthetic_config(), testing::busy_road_scenario(8));
  EXPECT_EQ(ha, episode_hashes(own3, 3));
  EXPECT_EQ(hb, episode_hashes(own4, 4));
  EXPECT_NE(ha, hb);  // the seeds matter (position noise), so the comparison can fail
  EXPECT_GT(ha.size(), 10u);
}

TEST(SceneModel, SharedByEnvsOnSeveralThreads) {
  const auto model = SceneModel::compile(synthetic_config(), testing::busy_road_scenario(8));
  std::vector<std::vector<std::uint64_t>> expected;
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    Env env(model);
    expected.push_back(episode_hashes(env, seed));
  }
  std::vector<std::vector<std::uint64_t>> got(4);
  std::vector<std::thread> threads;
  for (std::uint64_t seed = 0; seed < 4; ++seed)
    threads.emplace_back([&, seed] {
      Env env(model);
      for (int repeat = 0; repeat < 3; ++repeat) got[seed] = episode_hashes(env, seed);
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(got, expected);
}

TEST(SceneModel, WorkspacesShareTheRoadEdgeGeometry) {
  const auto model = SceneModel::compile(synthetic_config(0), testing::busy_road_scenario(2));
  const long before = model->road_edges().use_count();
  StepWorkspace w1(*model), w2(*model);
  EXPECT_EQ(model->road_edges().use_count(), before + 2);
  EXPECT_GT(model->road_edges()->num_segments(), 0);
  EXPECT_EQ(w1.checker.num_road_edge_segments(), model->road_edges()->num_segments());
  EXPECT_EQ(w1.lidar, nullptr);  // no rays configured
  EXPECT_EQ(model->road_edge_rays(), nullptr);
  const auto seeing = SceneModel::compile(synthetic_config(16), testing::busy_road_scenario(2));
  const long rays_before = seeing->road_edge_rays().use_count();
  StepWorkspace w3(*seeing), w4(*seeing);
  EXPECT_EQ(seeing->road_edge_rays().use_count(), rays_before + 2);
  ASSERT_NE(w3.lidar, nullptr);
}

TEST(SceneModel, PathsOfAStartStepAreBuiltOnce) {
  const auto model = SceneModel::compile(synthetic_config(0), testing::busy_road_scenario(2));
  EXPECT_EQ(&model->paths_from(10), &model->paths_from(10));
  EXPECT_EQ(&model->paths_from(20), &model->paths_from(20));
  EXPECT_NE(&model->paths_from(10), &model->paths_from(20));
  EXPECT_EQ(model->paths_from(20).size(), static_cast<std::size_t>(model->num_tracks()));
}

TEST(SceneModel, ErrorsNameTheSceneAndTheValue) {
  EnvConfig late = synthetic_config(0);
  late.start_step = 500;
  EXPECT_HAS(testing::error_of([&] { SceneModel::compile(late, testing::busy_road_scenario(1)); }), "start_step 500");
  EnvConfig unknown = synthetic_config(0);
  unknown.agents.overrides[4242] = ControllerSpec{"any", {}, {}};
  EXPECT_HAS(testing::error_of([&] { SceneModel::compile(unknown, testing::busy_road_scenario(1)); }), "agent id 4242");
  const auto model = SceneModel::compile(synthetic_config(0), testing::busy_road_scenario(1));
  EXPECT_HAS(testing::error_of([&] { model->track_index(777); }), "unknown agent id 777");
  EXPECT_FALSE(model->find_track(777).has_value());
}

std::vector<Action> track_actions(const SceneModel& model, int k) {
  std::vector<Action> actions(model.num_tracks());
  for (int i = 0; i < model.num_tracks(); ++i) actions[i] = wavy_action(model.scenario().tracks[i].id, k);
  return actions;
}

TEST(EvaluateStep, DependsOnlyOnModelStateAndActions) {
  const auto model = SceneModel::compile(synthetic_config(0), testing::busy_road_scenario(8));
  StepWorkspace w1(*model), w2(*model);
  std::mt19937_64 rng(5);
  const EnvState start = initial_state(*model, 10, 0.3, rng, w1);
  const std::uint64_t start_hash = state_hash(start);
  const StepOutcome first = evaluate_step(*model, start, track_actions(*model, 0), w1);
  // w2 first steps another state, so its checker holds other boxes when it steps `start`.
  StepOutcome later = evaluate_step(*model, first.next, track_actions(*model, 1), w2);
  later = evaluate_step(*model, later.next, track_actions(*model, 2), w2);
  const StepOutcome again = evaluate_step(*model, start, track_actions(*model, 0), w2);
  EXPECT_EQ(state_hash(start), start_hash);  // the input state is not touched
  EXPECT_EQ(state_hash(again.next), state_hash(first.next));
  EXPECT_EQ(again.rewards, first.rewards);
  EXPECT_EQ(again.end_reasons, first.end_reasons);
  EXPECT_EQ(again.clipped, first.clipped);
  EXPECT_NE(state_hash(later.next), state_hash(first.next));
  // The wavy actions leave the bounds for some agent: clipping is reported.
  int clipped = 0;
  for (std::uint8_t c : first.clipped) clipped += c;
  EXPECT_GT(clipped, 0);
}

TEST(EvaluateStep, ACollisionEndsTheAgentAndTheTimeLimitTruncates) {
  // Ego at 15 m/s, 8 m behind a stopped car in its lane: they overlap within a few steps.
  std::vector<Track> tracks{testing::straight_track(1, 0.0, 0.0, 15.0), testing::straight_track(2, 8.0, 0.0, 0.0)};
  EnvConfig c = synthetic_config(0);
  c.agents.others.name = kLogReplay;  // the stopped car replays its log
  c.episode_steps = 20;
  const auto model = SceneModel::compile(c, testing::scenario_with(tracks));
  StepWorkspace ws(*model);
  std::mt19937_64 rng(0);
  EnvState state = initial_state(*model, 10, 0.0, rng, ws);
  ASSERT_EQ(state.end_step, 30);
  ASSERT_EQ(state.live, (std::vector<std::uint8_t>{1, 0}));
  const std::vector<Action> keep(2, Action{});
  int steps = 0;
  StepOutcome out;
  do {
    out = evaluate_step(*model, state, keep, ws);
    state = out.next;
    ++steps;
  } while (out.end_reasons[0] == EndReason::kNone && steps < 20);
  EXPECT_EQ(out.end_reasons[0], EndReason::kCollision);
  EXPECT_LT(steps, 10);
  EXPECT_EQ(state.live[0], 0);
  EXPECT_LT(out.rewards[0], -5.0);  // the collision weight -10 dominates a step's progress
  // The finished ego leaves the world at the next step; the replayed car stays.
  const StepOutcome after = evaluate_step(*model, state, keep, ws);
  EXPECT_EQ(after.next.present[0], 0);
  EXPECT_EQ(after.next.present[1], 1);

  EnvConfig short_episode = synthetic_config(0);
  short_episode.episode_steps = 3;
  const auto m2 = SceneModel::compile(short_episode, testing::busy_road_scenario(0));
  StepWorkspace w2(*m2);
  EnvState s2 = initial_state(*m2, 10, 0.0, rng, w2);
  const std::vector<Action> idle(m2->num_tracks(), Action{});
  for (int k = 0; k < 2; ++k) {
    const StepOutcome o = evaluate_step(*m2, s2, idle, w2);
    EXPECT_FALSE(o.time_up);
    EXPECT_EQ(o.end_reasons[0], EndReason::kNone);
    s2 = o.next;
  }
  const StepOutcome last = evaluate_step(*m2, s2, idle, w2);
  EXPECT_TRUE(last.time_up);
  EXPECT_EQ(last.end_reasons[0], EndReason::kTimeLimit);
  EXPECT_STREQ(end_reason_name(last.end_reasons[0]), "time_limit");
}

TEST(StateHash, EveryBitOfTheStateCounts) {
  const auto model = SceneModel::compile(synthetic_config(0), testing::busy_road_scenario(2));
  StepWorkspace ws(*model);
  std::mt19937_64 rng(0);
  const EnvState s = initial_state(*model, 10, 0.0, rng, ws);
  EnvState moved = s;
  moved.agents[1].y_m = std::nextafter(moved.agents[1].y_m, 1e9);
  EnvState flagged = s;
  flagged.offroad[0] ^= 1;
  EXPECT_EQ(state_hash(s), state_hash(EnvState(s)));
  EXPECT_NE(state_hash(moved), state_hash(s));
  EXPECT_NE(state_hash(flagged), state_hash(s));
  EXPECT_EQ(hash_hex(0x1234abcdull), "000000001234abcd");
}

}  // namespace
}  // namespace imapsim
