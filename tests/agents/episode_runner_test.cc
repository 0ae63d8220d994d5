#include "agents/episode_runner.h"

#include <gtest/gtest.h>

#include <cmath>

#include "env/core/error.h"
#include "tests/support/expect_error.h"
#include "tests/support/scene_builder.h"

namespace imapsim {
namespace {

Env idm_env(int others) {
  EnvConfig c;
  c.name = "runner";
  c.agents.ego = {"idm", {{"desired_speed_mps", 12.0}}, {}};
  c.agents.others = {"constant_velocity", {}, {}};
  c.agents.others_radius_m = 100;
  c.episode_steps = 30;
  return Env(c, testing::busy_road_scenario(others));
}

TEST(EpisodeRunner, ControllersGetTheParamsWithTheirYamlTypes) {
  const ControllerParams numbers = to_controller_params(ControllerSpec{"hard_brake", {{"decel_mps2", 3.0}}, {}});
  EXPECT_EQ(numbers.get("decel_mps2", 0.0), 3.0);
  // A quoted number is a string: a numeric parameter says so, naming itself and the value.
  const ControllerParams quoted = to_controller_params(ControllerSpec{"hard_brake", {{"decel_mps2", "3"}}, {}});
  EXPECT_HAS(testing::error_of([&] { quoted.get("decel_mps2", 0.0); }), "'decel_mps2' must be a number, got '3'");
  const ControllerParams flags = to_controller_params(ControllerSpec{"cv", {{"yaw_rate_from_history", true}}, {}});
  EXPECT_TRUE(flags.get_bool("yaw_rate_from_history", false));
  const ControllerParams infinite = to_controller_params(ControllerSpec{"idm", {{"v", ParamValue::from_plain_scalar(".inf")}}, {}});
  EXPECT_HAS(testing::error_of([&] { infinite.get("v", 0.0); }), "must be finite");
}

TEST(EpisodeRunner, DrivesEveryAgentWithItsController) {
  Env env = idm_env(4);
  EpisodeRunner runner(env);
  EXPECT_EQ(runner.roles()[env.ego_index()], "idm");
  const EpisodeResult r = runner.run(0);
  EXPECT_EQ(r.metrics.steps, 30);
  EXPECT_EQ(r.returns.size(), 5u);
  // Constant velocity on a straight log at constant speed reproduces the log.
  EXPECT_NEAR(r.metrics.ade_others, 0.0, 1e-9);
  // IDM (desired 12 m/s, a 9 m/s leader 21 m ahead) leaves the log of a 10 m/s car.
  EXPECT_GT(r.metrics.fde_ego, 0.5);
  EXPECT_GT(std::abs(env.state().agents[env.ego_index()].speed_mps - 10.0), 0.5);
}

TEST(EpisodeRunner, SameSeedSameEpisode) {
  Env a = idm_env(4), b = idm_env(4);
  const EpisodeResult ra = EpisodeRunner(a).run(3), rb = EpisodeRunner(b).run(3);
  EXPECT_EQ(ra.returns, rb.returns);
  EXPECT_EQ(ra.metrics.ade_ego, rb.metrics.ade_ego);
}

TEST(EpisodeRunner, UnknownControllerNamesTheAgentAndTheKnownOnes) {
  EnvConfig c;
  c.name = "bad";
  c.agents.ego.name = "teleport";
  Env env(c, testing::busy_road_scenario(1));
  try {
    EpisodeRunner runner(env);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("agent 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("teleport"), std::string::npos) << msg;
    EXPECT_NE(msg.find("constant_velocity"), std::string::npos) << msg;
  }
}

TEST(EpisodeRunner, ExternalAgentsTakeTheCallersActionsTheOthersKeepTheirControllers) {
  Env env = idm_env(4);
  const int external = env.others().front();
  const AgentId id = env.scenario().tracks[external].id;
  EpisodeRunner runner(env, {external});
  EXPECT_EQ(runner.controller_of(external), nullptr);
  EXPECT_NE(runner.controller_of(env.ego_index()), nullptr);
  runner.reset(0);
  const int cv = env.others().back();
  ASSERT_NE(cv, external);
  const double v0 = env.state().agents[external].speed_mps, v0_cv = env.state().agents[cv].speed_mps;
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(runner.step({{id, Action{-2.0, 0.0}}}));
  // Braking at 2 m/s^2 for 1 s, where its constant-velocity controller would have kept the speed.
  EXPECT_NEAR(env.state().agents[external].speed_mps, v0 - 2.0, 1e-9);
  EXPECT_NEAR(env.state().agents[cv].speed_mps, v0_cv, 1e-9);
}

TEST(EpisodeRunner, ExternalActionErrorsNameTheAgent) {
  Env env = idm_env(2);
  const int external = env.others().front();
  const AgentId id = env.scenario().tracks[external].id;
  const AgentId ego = env.scenario().tracks[env.ego_index()].id;
  EpisodeRunner runner(env, {external});
  runner.reset(0);
  auto message = [&](const AgentMap<Action>& actions) {
    try {
      runner.step(actions);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({}).find("no action for agent " + std::to_string(id)), std::string::npos);
  EXPECT_NE(message({{id, {}}, {ego, {}}}).find("driven by its controller 'idm'"), std::string::npos);
  EXPECT_NE(message({{id, {}}, {424242, {}}}).find("424242"), std::string::npos);
  EXPECT_TRUE(runner.step({{id, {}}}));  // still usable after the errors
}

TEST(EpisodeRunner, NumericAndStringParams) {
  const ControllerParams p = to_controller_params({"idm", {{"desired_speed_mps", 12.5}, {"mode", "keep"}}, {}});
  EXPECT_EQ(p.numbers.at("desired_speed_mps"), 12.5);
  EXPECT_EQ(p.options.at("mode"), "keep");
}

}  // namespace
}  // namespace imapsim
