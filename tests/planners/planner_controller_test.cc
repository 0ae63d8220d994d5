// The planners as Env controllers (planners/planner_controller.h): receding horizon in closed
// loop, the replanning schedule, determinism, overlays, the YAML parameters and their errors;
// the planning scene a controller builds from the world, checked against the imap controller:
// with the ego executing a fixed plan in the Env and every other agent driven by the `imap`
// controller, the IMAP predictor's prediction for that plan is what the Env executes.
#include "planners/planner_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "agents/imap/imap_controller.h"
#include "agents/imap/model_io.h"
#include "agents/registry.h"
#include "agents/sampp/sampp.h"
#include "env/core/error.h"
#include "env/env.h"
#include "env/io/scenario_loader.h"
#include "env/scene_model.h"
#include "planners/ego_rollout.h"
#include "agents/imap/imap_predictor.h"
#include "agents/sampp/sampp_predictor.h"
#include "tests/planners/planning_fixture.h"
#include "tests/support/expect_error.h"
#include "tests/support/test_data.h"

namespace imapsim::planners {
namespace {

namespace fs = std::filesystem;
using imapsim::testing::error_of;

// The left lane (y = 3.7) of the synthetic two-lane road, in front of the ego.
ControllerParams lane_change_params(const std::string& predictor = "constant_velocity") {
  ControllerParams p;
  p.set_option("predictor", predictor);
  p.set("horizon", 30).set("samples", 32).set("elites", 4).set("iterations", 6).set("replan_every", 2);
  p.set_option("reference", "lane");
  p.set("lane_x", 20.0).set("lane_y", 3.7);
  p.set("reward.accel", 0.05).set("reward.yaw_rate", 0.5);
  p.set("drawn_samples", 5);
  return p;
}

EnvConfig synthetic_config() {
  EnvConfig c;
  c.name = "planner_controller_test";
  c.start_step = 10;
  c.episode_steps = 60;
  c.agents.ego.name = "mpc";
  c.agents.others.name = kLogReplay;
  c.termination.on_collision = false;
  return c;
}

struct EpisodeRun {
  std::vector<Action> actions;
  std::vector<std::map<std::string, double>> stats;
  std::vector<Vec2> ego;  // executed positions, steps 0..n
  std::vector<TrajectoryOverlay> first_overlays;
};

EpisodeRun run(const PlannerControllerConfig& config, std::uint64_t seed, int steps) {
  Env env(synthetic_config(), testing::lane_change_scene());
  env.reset(0);
  PlannerController pc(config);
  const std::vector<int> ego{env.ego_index()};
  pc.reset(env.view(), ego, seed);
  EpisodeRun r;
  r.ego.push_back(env.state().agents[ego[0]].position());
  for (int k = 0; k < steps && !env.done(); ++k) {
    std::vector<Action> out(1);
    pc.act(env.view(), ego, out);
    std::map<std::string, double> s;
    pc.stats(s);
    if (k == 0) pc.overlays(r.first_overlays);
    r.actions.push_back(out[0]);
    r.stats.push_back(s);
    env.step({{env.scenario().tracks[ego[0]].id, out[0]}});
    r.ego.push_back(env.state().agents[ego[0]].position());
  }
  return r;
}

TEST(PlannerController, ChangesIntoTheTargetLaneInClosedLoop) {
  torch::set_num_threads(1);
  const auto config = planner_config_from("mpc", lane_change_params());
  const EpisodeRun r = run(config, 1, 60);
  ASSERT_EQ(r.actions.size(), 60u);
  // Starts in the right lane (y = 0), ends centred in the left one (y = 3.7).
  EXPECT_NEAR(r.ego.front().y, 0.0, 1e-9);
  EXPECT_NEAR(r.ego.back().y, 3.7, 0.5);
  EXPECT_GT(r.ego.back().x, 30.0);  // and kept driving
  for (const Action& a : r.actions) {
    EXPECT_LE(std::fabs(a.accel_mps2), 5.0 + 1e-6);
    EXPECT_LE(std::fabs(a.yaw_rate_radps), 1.0 + 1e-6);
  }
}

// scenarios/planning/08 (a real WOMD val scene): the ego's logged route bends 29 degrees
// from the start, with parked cars along the outer edge. With the search's straight start the
// plan left the road in every episode (issue 15); starting from the reference guess and
// keeping the best sample, the mpc planner (constant-velocity predictions, the others replaying
// their logs) follows the route on the road. The weights are the YAML's.
bool planning_08_leaves_the_road(bool reference_guess) {
  EnvConfig c;
  c.name = "planning_08";
  c.scene = (imapsim::testing::shared_data_dir() / "womd" / "val" / "tfrecord-00642-of-01000_89.json.gz").string();
  c.start_step = 10;
  c.episode_steps = 60;
  c.agents.ego.name = "mpc";
  c.agents.others.name = kLogReplay;
  c.termination.on_collision = false;
  ControllerParams p;
  p.set_option("predictor", "constant_velocity");
  p.set("horizon", 30).set("samples", 64).set("elites", 8).set("iterations", 10).set("replan_every", 2);
  p.set("max_agents", 8).set("target_speed_mps", 8.7);
  p.set("reward.accel", 0.05).set("reward.yaw_rate", 0.5).set("reward.lane", 0.5).set("reward.speed", 0.02);
  p.set("reference_guess", reference_guess ? 1.0 : 0.0).set("keep_best_sample", reference_guess ? 1.0 : 0.0);
  Env env(load_scene_model(c));
  env.reset(0);
  PlannerController pc(planner_config_from("mpc", p));
  const std::vector<int> ego{env.ego_index()};
  pc.reset(env.view(), ego, 0);
  bool offroad = false;
  while (!env.done()) {
    std::vector<Action> out(1);
    pc.act(env.view(), ego, out);
    env.step({{env.scenario().tracks[ego[0]].id, out[0]}});
    offroad = offroad || env.state().offroad[ego[0]] != 0;
  }
  return offroad;
}

TEST(PlannerController, FollowsTheBendOfPlanning08OnTheRoad) {
  torch::set_num_threads(1);
  EXPECT_FALSE(planning_08_leaves_the_road(true));
  EXPECT_TRUE(planning_08_leaves_the_road(false));  // the old search, for the record
}

TEST(PlannerController, ReplansOnScheduleAndIsDeterministic) {
  torch::set_num_threads(1);
  auto config = planner_config_from("mpc", lane_change_params());
  const EpisodeRun a = run(config, 7, 7), b = run(config, 7, 7), c = run(config, 8, 7);
  ASSERT_EQ(a.actions.size(), 7u);
  bool differs = false;
  for (std::size_t k = 0; k < a.actions.size(); ++k) {
    EXPECT_EQ(a.actions[k].accel_mps2, b.actions[k].accel_mps2);
    EXPECT_EQ(a.actions[k].yaw_rate_radps, b.actions[k].yaw_rate_radps);
    differs |= a.actions[k].accel_mps2 != c.actions[k].accel_mps2;
    // replan_every = 2: plans at steps 0, 2, 4, 6 with their timing and convergence.
    const bool planned = k % 2 == 0;
    EXPECT_EQ(a.stats[k].at("planned"), planned ? 1.0 : 0.0) << "step " << k;
    EXPECT_EQ(a.stats[k].count("plan_time_s"), planned ? 1u : 0u);
    if (planned) {
      EXPECT_GT(a.stats[k].at("plan_time_s"), 0.0);
      EXPECT_GE(a.stats[k].at("iterations_to_1pct"), 1.0);
      EXPECT_LE(a.stats[k].at("iterations_to_1pct"), 6.0);
      EXPECT_EQ(a.stats[k].at("cem_iterations"), 6.0);
    }
  }
  EXPECT_TRUE(differs) << "another seed should draw other CEM samples";
}

TEST(PlannerController, OverlaysShowThePlanThePredictionsAndTheSamples) {
  torch::set_num_threads(1);
  const EpisodeRun r = run(planner_config_from("mpc", lane_change_params()), 1, 1);
  int plans = 0, predictions = 0, samples = 0;
  for (const auto& o : r.first_overlays) {
    if (o.kind == OverlayKind::kEgoPlan) {
      ++plans;
      ASSERT_FALSE(o.points_m.empty());
      EXPECT_LT((o.points_m.front() - r.ego.front()).norm(), 2.0);  // starts at the ego
      EXPECT_EQ(o.points_m.size(), 30u);
    }
    if (o.kind == OverlayKind::kPrediction) {
      ++predictions;
      ASSERT_TRUE(o.track_id.has_value());
      EXPECT_NE(*o.track_id, 1);  // never the ego (track 1)
    }
    samples += o.kind == OverlayKind::kCemSample;
  }
  EXPECT_EQ(plans, 1);
  EXPECT_EQ(predictions, 3);  // the three other vehicles
  EXPECT_EQ(samples, 5);      // drawn_samples
}

TEST(PlannerController, ParametersAreCheckedWithClearErrors) {
  auto p = lane_change_params();
  EXPECT_NE(error_of([&] { planner_config_from("ilf_mpc", p); }).find("controller 'mpc' with predictor"),
            std::string::npos);
  p.set_option("predictor", "oracle");
  EXPECT_NE(error_of([&] { planner_config_from("mpc", p); }).find("'predictor' must be"), std::string::npos);
  ControllerParams q = lane_change_params();
  q.numbers.erase("lane_y");
  EXPECT_NE(error_of([&] { planner_config_from("mpc", q); }).find("lane_x and lane_y"), std::string::npos);
  ControllerParams r = lane_change_params();
  r.set("replan_every", 40);
  EXPECT_NE(error_of([&] { planner_config_from("mpc", r); }).find("must not exceed the horizon"), std::string::npos);
  ControllerParams s = lane_change_params();
  s.set_option("reference", "road");
  EXPECT_NE(error_of([&] { planner_config_from("mpc", s); }).find("'reference' must be"), std::string::npos);
  ControllerParams t = lane_change_params();
  t.set_option("model", "/nonexistent/model.pt");
  t.set_option("predictor", "imap");
  EXPECT_NE(error_of([&] { PlannerController pc(planner_config_from("mpc", t)); }).find("/nonexistent/model.pt"),
            std::string::npos);
  // Reward weights are read from reward.<term>.
  ControllerParams w = lane_change_params();
  w.set("reward.lane", 3.5).set("reward.adversarial_speed", 2.0);
  const auto c = planner_config_from("mpc", w);
  EXPECT_EQ(c.mpc.weights.lane, 3.5);
  EXPECT_EQ(c.mpc.weights.adversarial_speed, 2.0);
  EXPECT_EQ(c.mpc.weights.accel, 0.05);
}

TEST(PlannerController, DrivesOnlyTheEgo) {
  Env env(synthetic_config(), testing::lane_change_scene());
  env.reset(0);
  PlannerController pc(planner_config_from("mpc", lane_change_params()));
  const std::vector<int> not_ego{1};
  EXPECT_NE(error_of([&] { pc.reset(env.view(), not_ego, 0); }).find("drives the scenario's ego only"),
            std::string::npos);
}

TEST(PlannerController, RegisteredNamesBuildFromParameters) {
  register_planner_controllers();
  register_planner_controllers();  // idempotent
  for (const char* name : {"ilf_mpc", "ibr_mpc", "mpc"}) EXPECT_TRUE(is_known_controller(name)) << name;
  auto p = lane_change_params();
  p.set("unknown_key", 1.0);
  EXPECT_NE(error_of([&] { make_controller("mpc", p); }).find("unknown_key"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// On a real WOMD scene with a tiny random IMAP policy: the planner's scene and the predictor.

fs::path tiny_imap_model() {
  static const fs::path path = [] {
    torch::manual_seed(5);
    imap::ImapConfig c;
    c.variant = imap::Variant::kMap;
    c.hidden = 16, c.gnn_width = 8, c.embed = 16, c.intent_heads = 4;
    imap::ImapNet net(c);
    learning::WindowConfig w;
    w.max_agents = 16, w.max_polylines = 24, w.points_per_segment = 10;
    const fs::path p = imapsim::testing::temp_dir() / "planner_controller_tiny_imap.pt";
    imap::save_model(p, net, w);
    return p;
  }();
  return path;
}

const Scenario& demo_scene() {
  static const Scenario s =
      load_scenario(imapsim::testing::source_dir() / "scenarios/womd/tfrecord-00132-of-00150_246.json.gz");
  return s;
}

TEST(PlannerController, ImapPredictionOfAFixedPlanEqualsTheImapControllerInTheEnv) {
  torch::set_num_threads(1);
  c10::InferenceMode guard;
  const fs::path model = tiny_imap_model();
  const auto loaded = imap::load_model_cached(model);
  constexpr int kH = 30;
  EnvConfig c;
  c.start_step = 10;
  c.episode_steps = kH;
  c.agents.ego.name = "fixed_plan";  // stepped by hand below
  c.agents.others.name = "imap";
  c.agents.others_radius_m = 50.0;
  c.termination.on_collision = false;
  Env env(c, demo_scene());
  env.reset(0);
  const int ego = env.ego_index();

  // The planner's view at the start step (same window sizes as the policy's).
  SceneBuildOptions o;
  o.max_agents = 16, o.agent_radius_m = 50.0, o.future_steps = kH;
  o.max_polylines = loaded->window.max_polylines, o.points_per_segment = loaded->window.points_per_segment;
  o.map_radius_m = loaded->window.map_radius_m;
  PlanningSceneBuilder builder(env.scenario(), o);
  const learning::PredictionScene ps = builder.build(env.view(), ego);

  // The world: the imap controller drives every other agent within 50 m (the same agents).
  std::vector<int> others;
  for (int i = 0; i < static_cast<int>(env.assignment().size()); ++i)
    if (env.assignment()[i].name == "imap" && env.state().present[i]) others.push_back(i);
  imap::ImapControllerConfig ic;
  ic.model = model;
  ic.max_agents = 16;
  ic.agent_radius_m = 50.0;
  imap::ImapController controller(ic);
  controller.reset(env.view(), others, 0);
  std::vector<int> a = builder.rows(), b = controller.scene_agents();
  ASSERT_GE(a.size(), 4u);
  std::sort(a.begin(), a.end()), std::sort(b.begin(), b.end());
  ASSERT_EQ(a, b) << "precondition: both see the same agents";

  // A fixed ego plan: gentle braking with a slight left turn.
  auto plan = torch::zeros({kH, 2});
  plan.select(1, 0).fill_(-1.0);
  plan.select(1, 1).fill_(0.05);
  imap::ImapPredictor predictor(loaded->net);
  predictor.prepare(ps, kH);
  const auto ego_states = rollout_ego(ps.ego_state0(), plan.unsqueeze(0), env.config().dynamics);
  const auto pred = predictor.predict(ego_states);

  for (int k = 0; k < kH; ++k) {
    std::vector<Action> out(others.size());
    controller.act(env.view(), others, out);
    AgentMap<Action> actions;
    for (std::size_t j = 0; j < others.size(); ++j) actions[env.scenario().tracks[others[j]].id] = out[j];
    actions[env.scenario().tracks[ego].id] = Action{plan[k][0].item<double>(), plan[k][1].item<double>()};
    env.step(actions);
  }
  const Se2& frame = builder.frame();
  double worst = 0.0;
  int compared = 0;
  for (std::size_t row = 1; row < builder.rows().size(); ++row) {
    const int i = builder.rows()[row];
    for (int k = 0; k < kH; ++k) {
      const EnvState& s = env.history()[k + 1];
      if (!s.present[i] || pred.mask[0][row][k].item<float>() < 0.5f) continue;
      const Vec2 p = frame.apply(s.agents[i].position());
      ++compared;
      worst = std::max({worst, std::fabs(p.x - pred.states[0][row][k][0].item<double>()),
                        std::fabs(p.y - pred.states[0][row][k][1].item<double>())});
    }
  }
  EXPECT_GE(compared, 3 * kH);
  // Float torch unicycle vs the engine's double one over 3 s.
  EXPECT_LT(worst, 2e-3) << "largest position difference, m";
}

TEST(PlannerController, TheShippedPolicyPredictsReactionsToTheEgoPlan) {
  // The lane-change scene with the shipped +Map model: an ego that brakes hard and one that
  // accelerates must lead to different predicted trajectories of the vehicle that follows it in
  // its lane (the planners' interaction rests on this). That vehicle is track 1057, 39 m behind
  // the ego at 25 m/s (scenarios/lane_change.yaml): behind an ego braking at 4 m/s^2 it closes the
  // gap within 3 s unless it brakes, behind one accelerating at 2 m/s^2 it need not.
  torch::set_num_threads(1);
  c10::InferenceMode guard;
  const auto loaded = imap::load_model_cached(imapsim::testing::source_dir() / "models/imap_map.pt");
  EnvConfig c;
  c.start_step = 10;
  c.agents.others.name = kLogReplay;
  Env env(c, demo_scene());
  env.reset(0);
  SceneBuildOptions o;
  o.future_steps = 30;
  const auto& w = loaded->window;  // the planning scene the planner controller builds for it
  o.history_steps = w.history_steps, o.max_polylines = w.max_polylines;
  o.points_per_segment = w.points_per_segment, o.map_radius_m = w.map_radius_m, o.map_selection = w.map_selection;
  PlanningSceneBuilder builder(env.scenario(), o);
  const learning::PredictionScene ps = builder.build(env.view(), env.ego_index());
  auto plans = torch::zeros({2, 30, 2});
  plans[0].select(1, 0).fill_(-4.0);
  plans[1].select(1, 0).fill_(2.0);
  const auto ego = rollout_ego(ps.ego_state0(), plans, env.config().dynamics);
  imap::ImapPredictor predictor(loaded->net);
  predictor.prepare(ps, 30);
  const auto p = predictor.predict(ego);
  // Followers: rows behind the ego in its lane (the planning frame is the ego's: x < 0, |y| < 2 m)
  // within 50 m. The vehicles 10-12 m behind the ego are in the lanes beside it; the policy
  // answers them by 0.15-0.5 m, which is a neighbour's answer, not a follower's.
  std::vector<long> followers;
  for (long k = 1; k < p.states.size(1); ++k) {
    const auto s0 = ps.scene.states[0][k][ps.current];
    const float x = s0[0].item<float>(), y = s0[1].item<float>();
    if (ps.scene.valid[0][k][ps.current].item<float>() > 0.5f && x < 0.0f && x > -50.0f && std::abs(y) < 2.0f)
      followers.push_back(k);
  }
  ASSERT_EQ(followers.size(), 1u) << "precondition: one vehicle follows the ego in its lane";
  const long f = followers[0];
  const long last = p.states.size(2) - 1;
  const double reaction = (p.states[0][f] - p.states[1][f]).narrow(-1, 0, 2).norm(2, -1).max().item<double>();
  const float speed_braking = p.states[0][f][last][4].item<float>(), speed_accelerating = p.states[1][f][last][4].item<float>();
  const float gap_braking = ego[0][last][0].item<float>() - p.states[0][f][last][0].item<float>();
  std::cout << "the follower's reaction over 3 s: " << reaction << " m; its speed after 3 s behind the braking ego "
            << speed_braking << " m/s, behind the accelerating one " << speed_accelerating
            << " m/s; its centre distance behind the braking ego " << gap_braking << " m\n";
  // The goal: the follower's predicted position moves by at least 1 m (the shipped +Map of
  // session 17: 12.2 m, its stage 1 of session 12: 9.5 m; the paper-letter +Map moved the nearest
  // vehicle behind the ego by 2 cm).
  EXPECT_GT(reaction, 1.0);
  // And it does so by braking: slower behind the braking ego, and after 3 s its centre still more
  // than 5 m (about a car length) behind the ego's.
  EXPECT_LT(speed_braking, speed_accelerating - 2.0f);
  EXPECT_GT(gap_braking, 5.0f);
}

TEST(SamppPredictor, DependsOnThePlanAndMasksTheEgo) {
  torch::set_num_threads(1);
  torch::manual_seed(2);
  sampp::SamppConfig c;
  c.variant = sampp::SamppVariant::kPlan;
  c.embed = 8, c.hidden = 16, c.heads = 2;
  sampp::SamppNet net(c);
  const auto ps = testing::planning_scene(testing::lane_change_scene(), 50, 6);
  sampp::SamppPredictor pred(net);
  pred.prepare(ps, 40);  // past the model's 3 s: constant velocity
  auto plans = torch::zeros({2, 40, 2});
  plans[1].select(1, 0).fill_(-4.0);
  const auto states = rollout_ego(ps.ego_state0(), plans, DynamicsConfig{});
  const auto p = pred.predict(states);
  ASSERT_EQ(p.states.sizes(), (std::vector<long>{2, 6, 40, 5}));
  EXPECT_TRUE(torch::isfinite(p.states).all().item<bool>());
  EXPECT_EQ(p.mask[0][0].sum().item<float>(), 0.0f);  // the ego's row
  EXPECT_EQ(p.mask[0][1].sum().item<float>(), 40.0f);  // a present agent
  EXPECT_EQ(p.mask[0][5].sum().item<float>(), 0.0f);  // padding
  // The plan is an input: braking changes the others' predicted positions.
  EXPECT_GT((p.states[0][1] - p.states[1][1]).narrow(-1, 0, 2).abs().max().item<float>(), 1e-4f);
  // Headings stay unit vectors.
  const auto u = p.states.narrow(-1, 2, 2).norm(2, -1);
  EXPECT_LT((u.narrow(1, 1, 3) - 1.0).abs().max().item<float>(), 1e-4f);
  // Without a plan, the scene's own future slots are the plan: predict_all of the same scene
  // with the braking plan written into them gives the same others.
  auto scene = ps;
  scene.scene.states = ps.scene.states.clone();
  scene.scene.states[0][0].narrow(0, ps.current + 1, 30).copy_(states[1].narrow(0, 0, 30));
  pred.prepare(scene, 40);
  const auto all = pred.predict_all();
  ASSERT_EQ(all.states.sizes(), (std::vector<long>{1, 6, 40, 5}));
  EXPECT_TRUE(torch::allclose(all.states[0][1], p.states[1][1], 1e-5, 1e-5));
  EXPECT_EQ(all.mask[0][0].sum().item<float>(), 40.0f);  // the ego is predicted too
  // The plain variant predicts from the history alone, and refuses to plan.
  sampp::SamppConfig plain = c;
  plain.variant = sampp::SamppVariant::kPlain;
  sampp::SamppPredictor bad{sampp::SamppNet(plain)};
  EXPECT_FALSE(bad.reactive());
  bad.prepare(ps, 40);
  EXPECT_EQ(bad.predict_all().states.sizes(), (std::vector<long>{1, 6, 40, 5}));
  EXPECT_NE(error_of([&] { bad.predict(states); }).find("plan variant"), std::string::npos);
}

}  // namespace
}  // namespace imapsim::planners
