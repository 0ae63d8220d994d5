#include "env/env_config.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>

#include "env/core/error.h"

namespace imapsim {
namespace {

EnvConfig parse(const std::string& yaml) { return EnvConfig::from_yaml_string(yaml, "/base", "test.yaml"); }

std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(EnvConfig, ParsesEveryKey) {
  const EnvConfig c = parse(R"(
name: demo
scene: womd/a.json.gz
start_step: 12
episode_steps: 40
recenter: false
seed: 9
dynamics: {dt_s: 0.1, max_accel_mps2: 4, max_yaw_rate_radps: 0.8}
agents:
  ego: {controller: idm, params: {desired_speed_mps: 12, lane: keep}}
  others: {controller: constant_velocity, radius_m: 30, types: [vehicle, cyclist]}
  rest: log_replay
  overrides:
    - {id: 42, controller: idm}
rewards: {progress: 2, collision: -3, offroad: -1, action_l2: -0.1, log_divergence: -0.5}
termination: {collision: false, offroad: true}
observation: {max_agents: 8, agent_radius_m: 40, max_road_points: 100, road_radius_m: 50, lidar_rays: 16, lidar_range_m: 30}
)");
  EXPECT_EQ(c.name, "demo");
  EXPECT_EQ(c.scene, "/base/womd/a.json.gz");
  EXPECT_EQ(c.start_step, 12);
  EXPECT_EQ(c.episode_steps, 40);
  EXPECT_FALSE(c.recenter);
  EXPECT_EQ(c.seed, 9u);
  EXPECT_EQ(c.dynamics.max_accel_mps2, 4);
  EXPECT_EQ(c.agents.ego.name, "idm");
  EXPECT_EQ(c.agents.ego.params.at("desired_speed_mps"), ParamValue(12.0));
  EXPECT_EQ(c.agents.ego.params.at("lane"), ParamValue("keep"));
  EXPECT_EQ(c.agents.others.name, "constant_velocity");
  EXPECT_EQ(c.agents.others_radius_m, 30);
  EXPECT_EQ(c.agents.others_types, (std::vector<AgentType>{AgentType::kVehicle, AgentType::kCyclist}));
  EXPECT_EQ(c.agents.overrides.at(42).name, "idm");
  EXPECT_EQ(c.rewards.log_divergence, -0.5);
  EXPECT_FALSE(c.termination.on_collision);
  EXPECT_TRUE(c.termination.on_offroad);
  EXPECT_EQ(c.observation.lidar_rays, 16);
  EXPECT_EQ(c.observation.size(), 7 + 8 * 13 + 100 * 12 + 16);
}

TEST(EnvConfig, ControllerParamsKeepTheirYamlTypes) {
  const EnvConfig c = parse(R"(
scene: a.json
agents:
  ego:
    controller: idm
    params: {a: 12, b: "12", c: 1.5e3, d: true, e: keep, f: 0x10, g: -.inf, h: '3', i: -7, j: False, k: 1.2.3,
             reward: {lane: 0.5, mode: "0.5"}}
)");
  const auto& p = c.agents.ego.params;
  EXPECT_EQ(p.at("a"), ParamValue(12.0));
  EXPECT_EQ(p.at("b"), ParamValue("12"));  // quoted: a string, not a number
  EXPECT_EQ(p.at("c"), ParamValue(1500.0));
  EXPECT_EQ(p.at("d"), ParamValue(true));
  EXPECT_EQ(p.at("e"), ParamValue("keep"));
  EXPECT_EQ(p.at("f"), ParamValue(16.0));
  ASSERT_TRUE(p.at("g").is_number());
  EXPECT_EQ(p.at("g").number(), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(p.at("h"), ParamValue("3"));
  EXPECT_EQ(p.at("i"), ParamValue(-7.0));
  EXPECT_EQ(p.at("j"), ParamValue(false));
  EXPECT_EQ(p.at("k"), ParamValue("1.2.3"));
  EXPECT_EQ(p.at("reward.lane"), ParamValue(0.5));
  EXPECT_EQ(p.at("reward.mode"), ParamValue("0.5"));
  EXPECT_EQ(ParamValue(0.1).to_string(), "0.1");
  EXPECT_EQ(ParamValue(true).to_string(), "true");
  EXPECT_EQ(ParamValue::from_plain_scalar("1e-3"), ParamValue(1e-3));
  EXPECT_EQ(ParamValue::from_plain_scalar("inf"), ParamValue("inf"));  // YAML spells it .inf
}

TEST(EnvConfig, DefaultsLogReplayEverything) {
  const EnvConfig c = parse("scene: /abs/x.json\n");
  EXPECT_EQ(c.scene, "/abs/x.json");
  EXPECT_EQ(c.agents.ego.name, kLogReplay);
  EXPECT_EQ(c.agents.others.name, kLogReplay);
  EXPECT_EQ(c.start_step, 10);
}

TEST(EnvConfig, DataVariableResolvesAgainstImapsimData) {
  const char* old = std::getenv("IMAPSIM_DATA");
  const std::string saved = old ? old : "";
  setenv("IMAPSIM_DATA", "/data/root", 1);
  const EnvConfig c = parse("scene: $IMAPSIM_DATA/womd/val/x.json.gz\n");
  if (old)
    setenv("IMAPSIM_DATA", saved.c_str(), 1);
  else
    unsetenv("IMAPSIM_DATA");
  EXPECT_EQ(c.scene, "/data/root/womd/val/x.json.gz");
}

TEST(EnvConfig, ControllerFilePathsResolveAgainstTheYamlFolder) {
  const EnvConfig c = parse(R"(
scene: womd/a.json.gz
agents:
  ego: {controller: idm}
  others: {controller: imap, params: {model: ../models/m.pt}}
  overrides: [{id: 7, controller: imap, params: {model: m2.pt}}]
)");
  EXPECT_EQ(c.scene, "/base/womd/a.json.gz");
  // Every spec read from the file carries the folder its relative paths are written against.
  EXPECT_EQ(c.agents.others.base_dir, std::filesystem::path("/base"));
  EXPECT_EQ(c.agents.overrides.at(7).base_dir, std::filesystem::path("/base"));
  EXPECT_EQ(resolve_data_path(c.agents.others.params.at("model").string(), c.agents.others.base_dir),
            std::filesystem::path("/base/../models/m.pt"));
  EXPECT_EQ(resolve_data_path("/abs/m.pt", "/base"), std::filesystem::path("/abs/m.pt"));
  EXPECT_EQ(resolve_data_path("m.pt", ""), std::filesystem::path("m.pt"));  // no folder: working directory
}

TEST(EnvConfig, ErrorsNameTheFileAndTheKey) {
  const auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos && msg.find("test.yaml") != std::string::npos;
  };
  EXPECT_TRUE(has(error_of("start_step: 3\n"), "missing required key 'scene'"));
  EXPECT_TRUE(has(error_of("scene: a\nepisode_stepz: 3\n"), "unknown key 'episode_stepz'"));
  EXPECT_TRUE(has(error_of("scene: a\nrewards: {colision: 1}\n"), "rewards: unknown key 'colision'"));
  EXPECT_TRUE(has(error_of("scene: a\nstart_step: 2.5\n"), "start_step must be an integer"));
  EXPECT_TRUE(has(error_of("scene: a\nstart_step: soon\n"), "start_step"));
  EXPECT_TRUE(has(error_of("scene: a\nepisode_steps: 0\n"), "episode_steps must be >= 1"));
  EXPECT_TRUE(has(error_of("scene: a\nrewards: {progress: .nan}\n"), "progress must be a finite number"));
  EXPECT_TRUE(has(error_of("scene: a\nagents: {others: {types: [truck]}}\n"), "unknown agent type 'truck'"));
  EXPECT_TRUE(has(error_of("scene: a\nagents: {overrides: [{controller: idm}]}\n"), "needs an 'id'"));
  EXPECT_TRUE(has(error_of("scene: a\ndynamics: {dt_s: -1}\n"), "must be positive"));
  EXPECT_TRUE(has(error_of("scene: [a\n"), "invalid YAML"));
  EXPECT_TRUE(has(error_of("- a\n- b\n"), "must be a YAML mapping"));
}

TEST(EnvConfig, MissingFileIsAnError) {
  EXPECT_THROW(EnvConfig::from_file("/nonexistent/scenario.yaml"), Error);
}

}  // namespace
}  // namespace imapsim

namespace imapsim {
namespace {

TEST(EnvConfig, TellsScenarioYamlsFromDataFiles) {
  EXPECT_TRUE(is_scenario_yaml("scenarios/default.yaml"));
  EXPECT_TRUE(is_scenario_yaml("a/b.yml"));
  EXPECT_FALSE(is_scenario_yaml("scenarios/womd/tfrecord-00015-of-00150_a898cbc905050656.json.gz"));
  EXPECT_FALSE(is_scenario_yaml("scene.xml"));
  EXPECT_FALSE(is_scenario_yaml("yaml"));
}

}  // namespace
}  // namespace imapsim
