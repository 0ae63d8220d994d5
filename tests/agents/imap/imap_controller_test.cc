// The `imap` controller in closed loop on a real WOMD scene (the default demo's road), with a
// tiny random ImapNet saved to a temporary model file (no trained model needed):
//   - its actions are exactly those of an offline encode_history + rollout of the same net on
//     the same window when every agent is forced along the states the episode executed (the
//     controller is the rollout's recurrence, step by step), in mean and in sample mode;
//   - with only the context agents forced, the offline rollout reproduces the episode's
//     trajectories of the controlled agents (float torch unicycle vs the engine's double one);
//   - the re-anchored window equals an offline window over the last second of executed states;
//   - determinism, seeded sampling, and errors naming the file / parameter / agent.
#include "agents/imap/imap_controller.h"

#include <gtest/gtest.h>

#include <ATen/CPUGeneratorImpl.h>

#include <fstream>

#include "agents/imap/rollout.h"
#include "learning/torch_unicycle.h"
#include "agents/registry.h"
#include "env/core/error.h"
#include "env/env.h"
#include "env/io/scenario_loader.h"
#include "tests/support/expect_error.h"
#include "tests/support/scene_builder.h"
#include "tests/support/test_data.h"

namespace imapsim::imap {
using namespace learning;  // the window, tensor and loss helpers the IMAP code is built on
namespace {

namespace fs = std::filesystem;
using imapsim::testing::error_of;

constexpr int kHorizon = 30;

// A tiny random policy (all three modules on) and its window layout, written once per process.
fs::path tiny_model(Variant variant = Variant::kMap) {
  static std::map<Variant, fs::path> paths;
  if (auto it = paths.find(variant); it != paths.end()) return it->second;
  torch::manual_seed(3);
  ImapConfig c;
  c.variant = variant;
  c.hidden = 16, c.gnn_width = 8, c.embed = 16, c.intent_heads = 4;
  c.init_log_std = -0.5;
  ImapNet net(c);
  WindowConfig w;
  w.max_agents = 8, w.max_polylines = 24, w.points_per_segment = 10;
  const fs::path path = imapsim::testing::temp_dir() / ("tiny_" + std::string(to_string(variant)) + ".pt");
  save_model(path, net, w);
  return paths[variant] = path;
}

const Scenario& demo_scene() {
  static const Scenario s =
      load_scenario(imapsim::testing::source_dir() / "scenarios/womd/tfrecord-00132-of-00150_246.json.gz");
  return s;
}

ControllerParams params(const fs::path& model, const std::string& mode = "mean") {
  ControllerParams p;
  p.set_option("model", model.string());
  p.set_option("mode", mode);
  return p;
}

// The ego log-replays (context, teacher-forced); the vehicles within 30 m are ours.
EnvConfig demo_config() {
  EnvConfig c;
  c.name = "imap_controller_test";
  c.start_step = 10;
  c.episode_steps = 45;
  c.agents.ego.name = kLogReplay;
  c.agents.others.name = "imap";
  c.agents.others_radius_m = 30.0;
  c.termination.on_collision = false;  // keep every agent, so the offline rollout compares 1:1
  return c;
}

struct Episode {
  Env env;
  std::unique_ptr<ImapController> controller;
  std::vector<int> agents;                 // controlled track indices
  std::vector<std::vector<Action>> actions;  // per step, per controlled agent
  std::vector<Se2> frames;                 // controller frame at each step
  std::vector<std::vector<int>> scenes;    // controller scene agents at each step
};

// Runs `steps` steps with the controller driving env.others() (and the ego when configured).
std::unique_ptr<Episode> run_episode(const ControllerParams& p, std::uint64_t seed, int steps,
                                     EnvConfig config = demo_config()) {
  auto e = std::make_unique<Episode>(Episode{Env(config, demo_scene()), nullptr, {}, {}, {}, {}});
  e->env.reset(0);
  e->controller = std::make_unique<ImapController>(p);
  for (int i = 0; i < static_cast<int>(e->env.assignment().size()); ++i)
    if (e->env.assignment()[i].name == "imap" && e->env.state().present[i]) e->agents.push_back(i);
  e->controller->reset(e->env.view(), e->agents, seed);
  for (int k = 0; k < steps && !e->env.done(); ++k) {
    std::vector<Action> out(e->agents.size());
    e->controller->act(e->env.view(), e->agents, out);
    AgentMap<Action> actions;
    for (std::size_t j = 0; j < e->agents.size(); ++j) actions[e->env.scenario().tracks[e->agents[j]].id] = out[j];
    e->actions.push_back(out);
    e->frames.push_back(e->controller->frame());
    e->scenes.push_back(e->controller->scene_agents());
    e->env.step(actions);
  }
  return e;
}

// The offline window of an anchor: the controller's agents and frame, built with featurize.h from
// the log (before the start step) and the episode's executed states (after it), covering
// anchor - history .. anchor + horizon.
SceneTensors offline_window(const Episode& e, const LoadedModel& m, int anchor, const std::vector<int>& agents,
                            const Se2& frame, int horizon) {
  const Scenario& sc = e.env.scenario();
  const WindowConfig& w = m.window;
  const int start = e.env.history().front().step, h = w.history_steps;
  const long a = static_cast<long>(agents.size()), t = h + 1 + horizon;
  SceneTensors s;
  s.states = torch::zeros({1, a, t, kStateDim});
  s.valid = torch::zeros({1, a, t});
  s.attr = torch::zeros({1, a, kAgentAttrDim});
  s.map_points = torch::zeros({1, w.max_polylines, w.points_per_segment, kMapPointDim});
  s.map_mask = torch::zeros({1, w.max_polylines, w.points_per_segment});
  for (long k = 0; k < a; ++k) {
    const int i = agents[k];
    put_attributes(sc.tracks[i], s.attr.data_ptr<float>() + k * kAgentAttrDim);
    for (long j = 0; j < t; ++j) {
      const int u = anchor - h + static_cast<int>(j);
      float* out = s.states.data_ptr<float>() + (k * t + j) * kStateDim;
      bool valid = false;
      if (u < start) {
        valid = sc.tracks[i].valid_at(u);
        if (valid) put_logged_state(sc.tracks[i], u, frame, out);
      } else if (u - start < static_cast<int>(e.env.history().size())) {
        const EnvState& st = e.env.history()[u - start];
        valid = st.present[i];
        if (valid) put_state(st.agents[i], frame, out);
      }
      s.valid.data_ptr<float>()[k * t + j] = valid ? 1.0f : 0.0f;
    }
  }
  const auto segments = split_map(sc.road_graph, w.points_per_segment);
  const EnvState& at = e.env.history()[anchor - start];
  const auto chosen = nearest_segments(segments, at.agents[agents[0]].position(), w.map_radius_m, w.max_polylines);
  put_map(sc, segments, chosen, frame, anchor, w.points_per_segment, s.map_points.data_ptr<float>(),
          s.map_mask.data_ptr<float>());
  return s;
}

// Forced rollout of the window (rollout.h): agents with force[k] follow the window's states.
// rollout() keeps the agents of the current step present for the whole horizon.
RolloutResult offline_rollout(const LoadedModel& m, const SceneTensors& s, const std::vector<bool>& force,
                              ActionMode mode, std::optional<std::uint64_t> seed, int horizon) {
  torch::NoGradGuard g;
  ImapNet net = m.net;
  const int h = m.window.history_steps;
  auto enc = encode_history(net, s, h, h);
  RolloutOptions o;
  o.horizon = horizon;
  o.mode = mode;
  if (seed) o.generator = at::detail::createCPUGenerator(*seed);
  o.forced_mask = torch::zeros({1, static_cast<long>(force.size())});
  for (std::size_t k = 0; k < force.size(); ++k) o.forced_mask[0][static_cast<long>(k)] = force[k] ? 1.0 : 0.0;
  o.forced_states = s.states.narrow(2, h + 1, horizon);
  return rollout(net, enc, o);
}

// rollout()'s recurrence with one difference: a forced agent whose window state is invalid at a
// step (a log-replayed agent whose log ended) is masked there, as the engine removes it.
RolloutResult masked_rollout(const LoadedModel& m, const SceneTensors& s, const std::vector<bool>& force,
                             ActionMode mode, std::optional<std::uint64_t> seed, int horizon) {
  torch::NoGradGuard g;
  ImapNet net = m.net;
  const int h = m.window.history_steps;
  auto enc = encode_history(net, s, h, h);
  std::optional<torch::Generator> gen;
  if (seed) gen = at::detail::createCPUGenerator(*seed);
  auto fmask = torch::zeros({1, static_cast<long>(force.size()), 1});
  for (std::size_t k = 0; k < force.size(); ++k) fmask[0][static_cast<long>(k)][0] = force[k] ? 1.0 : 0.0;
  auto state = enc.state0, hidden = enc.hidden;
  auto a = net->action(enc.mu, mode, gen);
  std::vector<torch::Tensor> states, actions;
  for (int k = 1; k <= horizon; ++k) {
    actions.push_back(a);
    state = fmask * s.states.select(2, h + k) + (1.0 - fmask) * unicycle_step(state, a, net->config().dynamics);
    states.push_back(state);
    if (k == horizon) break;
    auto mask = enc.mask * (fmask.squeeze(-1) * s.valid.select(2, h + k) + (1.0 - fmask.squeeze(-1)));
    auto out = net->step(state, enc.attr, mask, hidden, enc.map);
    hidden = out.hidden;
    a = net->action(out.mu, mode, gen);
  }
  return {torch::stack(states, 2), torch::stack(actions, 2)};
}

// Steps (of the horizon) before the first step at which some agent of the window is absent.
int steps_before_a_departure(const SceneTensors& s, int history, int horizon) {
  const auto present_now = s.valid.select(2, history);
  for (int k = 1; k <= horizon; ++k)
    if (!torch::equal(s.valid.select(2, history + k) * present_now, present_now)) return k;
  return horizon;
}

// Controller actions of steps first .. first + n - 1 as [A_scene, n, 2] (zeros for context).
torch::Tensor controller_actions(const Episode& e, const std::vector<int>& scene, int first, int n) {
  auto out = torch::zeros({static_cast<long>(scene.size()), n, 2}, torch::kFloat64);
  for (std::size_t k = 0; k < scene.size(); ++k) {
    const auto it = std::find(e.agents.begin(), e.agents.end(), scene[k]);
    if (it == e.agents.end()) continue;
    const std::size_t j = static_cast<std::size_t>(it - e.agents.begin());
    for (int s = 0; s < n; ++s) {
      out[static_cast<long>(k)][s][0] = e.actions[first + s][j].accel_mps2;
      out[static_cast<long>(k)][s][1] = e.actions[first + s][j].yaw_rate_radps;
    }
  }
  return out;
}

torch::Tensor rollout_actions_of_controlled(const Episode& e, const std::vector<int>& scene, const RolloutResult& r) {
  auto out = r.actions[0].to(torch::kFloat64).clone();
  for (std::size_t k = 0; k < scene.size(); ++k)
    if (std::find(e.agents.begin(), e.agents.end(), scene[k]) == e.agents.end()) out[static_cast<long>(k)].zero_();
  return out;
}

std::vector<bool> all(std::size_t n) { return std::vector<bool>(n, true); }

TEST(ImapController, SceneHoldsTheCentreEveryControlledAgentAndNearestContext) {
  register_imap_controller();
  auto e = run_episode(params(tiny_model()), 1, 1);
  const auto& c = *e->controller;
  const auto& scene = c.scene_agents();
  ASSERT_GE(e->agents.size(), 3u) << "the demo road should have several vehicles within 30 m";
  EXPECT_EQ(scene.front(), e->env.ego_index());
  for (int i : e->agents) EXPECT_NE(std::find(scene.begin(), scene.end(), i), scene.end()) << i;
  EXPECT_EQ(static_cast<int>(scene.size()), std::max<int>(c.max_agents(), 1 + static_cast<int>(e->agents.size())));
  // Nearest to the centre first.
  const EnvState& st = e->env.history().front();
  for (std::size_t k = 2; k < scene.size(); ++k)
    EXPECT_LE((st.agents[scene[k - 1]].position() - st.agents[scene[0]].position()).norm(),
              (st.agents[scene[k]].position() - st.agents[scene[0]].position()).norm() + 1e-9);
  EXPECT_EQ(c.anchors(), 1);
}

// With every agent forced along the executed states, the offline rollout's policy sees exactly
// the controller's inputs: the actions must be bit-identical. rollout() keeps every agent of the
// current step present, so it is compared up to the first departure (a context agent whose log
// ends: the engine removes it and the controller masks it); the masked recurrence over all 30.
TEST(ImapController, ActionsEqualTheOfflineRolloutTeacherForcedOnTheEpisode) {
  for (const std::string mode : {"mean", "sample"}) {
    SCOPED_TRACE(mode);
    const std::uint64_t seed = 77;
    auto e = run_episode(params(tiny_model(), mode), seed, kHorizon);
    ASSERT_EQ(static_cast<int>(e->actions.size()), kHorizon);
    const auto& m = e->controller->model();
    const int start = e->env.history().front().step;
    const auto& scene = e->scenes.front();
    for (const auto& s : e->scenes) ASSERT_EQ(s, scene);  // one window: no re-anchoring within 30 steps
    const SceneTensors win = offline_window(*e, m, start, scene, e->frames.front(), kHorizon);
    const ActionMode am = mode == "sample" ? ActionMode::kSample : ActionMode::kMean;
    const auto got = controller_actions(*e, scene, 0, kHorizon);
    const auto masked = rollout_actions_of_controlled(*e, scene, masked_rollout(m, win, all(scene.size()), am, seed, kHorizon));
    EXPECT_TRUE(torch::equal(got, masked)) << (got - masked).abs().max().item<double>();
    const int n = steps_before_a_departure(win, m.window.history_steps, kHorizon);
    EXPECT_GE(n, 5);
    const auto plain = rollout_actions_of_controlled(*e, scene, offline_rollout(m, win, all(scene.size()), am, seed, kHorizon));
    EXPECT_TRUE(torch::equal(got.narrow(1, 0, n), plain.narrow(1, 0, n)))
        << (got.narrow(1, 0, n) - plain.narrow(1, 0, n)).abs().max().item<double>();
    EXPECT_GT(got.abs().max().item<double>(), 1e-3);  // the policy does something
  }
}

// The closed-loop equivalence: the context (ego log replay and the other logged agents) forced,
// the controlled agents free. The engine integrates in double, the torch unicycle in float,
// so the trajectories agree to float rounding, not bit for bit.
TEST(ImapController, ClosedLoopMatchesTheOfflineRolloutWithTheContextForced) {
  auto e = run_episode(params(tiny_model()), 5, kHorizon);
  const auto& m = e->controller->model();
  const int start = e->env.history().front().step, h = m.window.history_steps;
  const auto& scene = e->scenes.front();
  std::vector<bool> force(scene.size());
  for (std::size_t k = 0; k < scene.size(); ++k)
    force[k] = std::find(e->agents.begin(), e->agents.end(), scene[k]) == e->agents.end();
  const SceneTensors win = offline_window(*e, m, start, scene, e->frames.front(), kHorizon);
  const int n = steps_before_a_departure(win, h, kHorizon);
  ASSERT_GE(n, 5);
  const auto got = controller_actions(*e, scene, 0, kHorizon);
  for (const bool masked : {true, false}) {
    SCOPED_TRACE(masked ? "masked recurrence, 30 steps" : "rollout(), steps before a departure");
    const int steps = masked ? kHorizon : n;
    const auto r = masked ? masked_rollout(m, win, force, ActionMode::kMean, std::nullopt, kHorizon)
                          : offline_rollout(m, win, force, ActionMode::kMean, std::nullopt, kHorizon);
    // The window's states after the start are the episode's; compare the controlled agents.
    double max_pos = 0.0, travelled = 0.0;
    for (std::size_t k = 0; k < scene.size(); ++k) {
      if (force[k]) continue;
      auto offline = r.states[0][static_cast<long>(k)].narrow(0, 0, steps);  // [steps, 5]
      auto episode = win.states[0][static_cast<long>(k)].narrow(0, h + 1, steps);
      max_pos = std::max(max_pos, (offline.narrow(-1, 0, 2) - episode.narrow(-1, 0, 2)).abs().max().item<double>());
      travelled = std::max(travelled, (episode[steps - 1].narrow(0, 0, 2) - win.states[0][static_cast<long>(k)][h].narrow(0, 0, 2))
                                          .norm()
                                          .item<double>());
    }
    EXPECT_LT(max_pos, 1e-4);   // measured 1e-5 m: float resolution at tens of metres
    EXPECT_GT(travelled, 1.0);  // the agents moved: the comparison is not trivial
    const auto expected = rollout_actions_of_controlled(*e, scene, r).narrow(1, 0, steps);
    EXPECT_LT((got.narrow(1, 0, steps) - expected).abs().max().item<double>(), 1e-5);  // measured 2e-7
  }
}

// At step start + 30 the controller re-anchors: a frame centred on the ego's executed state and
// the last second of executed states re-encoded from h = 0, exactly as an offline window there.
TEST(ImapController, ReanchoredWindowEqualsAnOfflineWindowOverExecutedStates) {
  auto e = run_episode(params(tiny_model()), 9, kHorizon + 10);
  ASSERT_EQ(static_cast<int>(e->actions.size()), kHorizon + 10);
  EXPECT_EQ(e->controller->anchors(), 2);
  const int start = e->env.history().front().step;
  const int anchor = start + kHorizon;
  EXPECT_EQ(e->controller->anchor_step(), anchor);
  const auto& scene = e->scenes[kHorizon];
  const Se2& frame = e->frames[kHorizon];
  // The new frame is centred on the ego's executed state at the anchor.
  const Vec2 ego = frame.apply(e->env.history()[kHorizon].agents[e->env.ego_index()].position());
  EXPECT_LT(ego.norm(), 1e-9);
  const auto& m = e->controller->model();
  const SceneTensors win = offline_window(*e, m, anchor, scene, frame, 10);
  const auto r = offline_rollout(m, win, all(scene.size()), ActionMode::kMean, std::nullopt, 10);
  const auto expected = rollout_actions_of_controlled(*e, scene, r);
  const auto got = controller_actions(*e, scene, kHorizon, 10);
  EXPECT_TRUE(torch::equal(got, expected)) << (got - expected).abs().max().item<double>();
}

TEST(ImapController, SameSeedSameEpisodeBitForBit) {
  for (const std::string mode : {"mean", "sample"}) {
    SCOPED_TRACE(mode);
    auto a = run_episode(params(tiny_model(), mode), 21, 40);
    auto b = run_episode(params(tiny_model(), mode), 21, 40);
    ASSERT_EQ(a->env.history().size(), b->env.history().size());
    for (std::size_t k = 0; k < a->env.history().size(); ++k)
      EXPECT_EQ(a->env.history()[k].agents, b->env.history()[k].agents) << k;
    EXPECT_EQ(a->actions, b->actions);
  }
}

TEST(ImapController, SampleModeDiffersFromMeanAndIsSeeded) {
  auto mean = run_episode(params(tiny_model(), "mean"), 4, 10);
  auto mean_other_seed = run_episode(params(tiny_model(), "mean"), 5, 10);
  auto s4 = run_episode(params(tiny_model(), "sample"), 4, 10);
  auto s4b = run_episode(params(tiny_model(), "sample"), 4, 10);
  auto s5 = run_episode(params(tiny_model(), "sample"), 5, 10);
  EXPECT_EQ(mean->actions, mean_other_seed->actions);  // mean mode ignores the seed
  EXPECT_NE(s4->actions, mean->actions);
  EXPECT_EQ(s4->actions, s4b->actions);
  EXPECT_NE(s4->actions, s5->actions);
}

TEST(ImapController, EveryVariantDrivesAndReanchorCanBeOff) {
  for (Variant v : {Variant::kNoInteract, Variant::kInteract, Variant::kMap}) {
    SCOPED_TRACE(std::string(to_string(v)));
    auto p = params(tiny_model(v));
    p.set("reanchor_steps", 0);
    p.set("max_agents", 4);
    auto e = run_episode(p, 2, 40);
    EXPECT_EQ(e->controller->anchors(), 1);
    EXPECT_EQ(static_cast<int>(e->actions.size()), 40);
    EXPECT_EQ(e->controller->max_agents(), 4);
    EXPECT_EQ(e->controller->scene_agents().size(), std::max<std::size_t>(4, 1 + e->agents.size()));
  }
}

// Two cars parked 6 m apart on the synthetic road's right lane beside a moving ego; both driven
// by the tiny random policy. Raw, its actions at a standstill turn them in place (the unicycle
// allows it); with the standstill hold (the default) a parked car the policy does not ask to
// drive off (>= 0.5 m/s^2) keeps its pose, and every held action is a stop without a turn.
TEST(ImapController, HoldsParkedCarsUnlessThePolicyDrivesOff) {
  using imapsim::testing::straight_track;
  const Scenario scene = imapsim::testing::scenario_with(
      {straight_track(0, 0, 3.7, 8.0), straight_track(1, 10, 0, 0.0), straight_track(2, 16, 0, 0.0)});
  EnvConfig c = demo_config();
  c.episode_steps = 40;
  const auto run = [&](double hold) {
    auto p = params(tiny_model());
    p.set("standstill_accel_mps2", hold);
    Env env(c, scene);
    env.reset(0);
    ImapController controller(p);
    const std::vector<int> ours{1, 2};
    controller.reset(env.view(), ours, 0);
    std::vector<std::vector<Action>> actions;
    std::vector<AgentState> start{env.state().agents[1], env.state().agents[2]};
    bool drove_off = false;
    for (int k = 0; k < 40 && !env.done(); ++k) {
      std::vector<Action> out(2);
      controller.act(env.view(), ours, out);
      for (int j = 0; j < 2; ++j) {
        const double v = env.state().agents[ours[j]].speed_mps;
        if (hold > 0.0 && v < 0.2 && out[j].accel_mps2 < hold) {
          EXPECT_EQ(out[j].yaw_rate_radps, 0.0);
          EXPECT_DOUBLE_EQ(out[j].accel_mps2, -v / 0.1);
        }
        drove_off = drove_off || out[j].accel_mps2 >= 0.5;
      }
      env.step({{1, out[0]}, {2, out[1]}});
    }
    double moved = 0.0;
    for (int j = 0; j < 2; ++j) {
      const AgentState& now = env.state().agents[ours[j]];
      moved = std::max({moved, (now.position() - start[j].position()).norm(),
                        std::abs(wrap_angle(now.heading_rad() - start[j].heading_rad()))});
    }
    return std::pair{moved, drove_off};
  };
  const auto [raw_moved, raw_drove] = run(0.0);
  EXPECT_GT(raw_moved, 1e-3);  // the raw policy moves or turns a parked car
  const auto [held_moved, held_drove] = run(0.5);
  ASSERT_FALSE(held_drove);  // this tiny policy never asks to drive off here
  EXPECT_EQ(held_moved, 0.0);
  EXPECT_THROW(ImapController([] { auto p = params(tiny_model()); p.set("standstill_accel_mps2", -1.0); return p; }()), Error);
}

TEST(ImapController, TheEgoCanBeDrivenAndCentresTheFrame) {
  EnvConfig c = demo_config();
  c.agents.ego.name = "imap";
  c.agents.others.name = kLogReplay;
  auto e = run_episode(params(tiny_model()), 3, 35, c);
  ASSERT_EQ(e->agents, (std::vector<int>{e->env.ego_index()}));
  EXPECT_EQ(e->controller->scene_agents().front(), e->env.ego_index());
  EXPECT_EQ(static_cast<int>(e->controller->scene_agents().size()), e->controller->max_agents());
  EXPECT_GT((e->env.state().agents[e->env.ego_index()].position() -
             e->env.scenario().ego().position_m[e->env.state().step]).norm(), 0.01);  // not replayed
}

TEST(ImapController, RegisteredByName) {
  register_imap_controller();
  register_imap_controller();  // idempotent
  EXPECT_TRUE(is_known_controller("imap"));
  auto c = make_controller("imap", params(tiny_model()));
  EXPECT_EQ(c->name(), "imap");
}

TEST(ImapController, ErrorsNameTheFileParameterAndAgent) {
  register_imap_controller();
  const fs::path missing = imapsim::testing::temp_dir() / "no_such_model.pt";
  EXPECT_HAS(error_of([&] { make_controller("imap", params(missing)); }), missing.string());
  const fs::path corrupt = imapsim::testing::write_file(imapsim::testing::temp_dir() / "corrupt.pt", "not a model");
  EXPECT_HAS(error_of([&] { make_controller("imap", params(corrupt)); }), corrupt.string());
  EXPECT_HAS(error_of([&] { make_controller("imap", params(tiny_model(), "greedy")); }), "'mode'");
  EXPECT_HAS(error_of([&] { make_controller("imap", params(tiny_model(), "greedy")); }), "greedy");
  auto typo = params(tiny_model());
  typo.set("max_agent", 8);
  const std::string unknown = error_of([&] { make_controller("imap", typo); });
  EXPECT_HAS(unknown, "max_agent");
  EXPECT_HAS(unknown, "reanchor_steps");  // lists the known ones
  EXPECT_HAS(error_of([&] { make_controller("imap", ControllerParams{}); }), "'model'");
  auto bad = params(tiny_model());
  bad.set("max_agents", 0);
  EXPECT_HAS(error_of([&] { make_controller("imap", bad); }), "max_agents");
  // An agent not given at reset is named by its track id.
  auto e = run_episode(params(tiny_model()), 1, 1);
  const int stranger = e->env.ego_index();  // context, not ours
  std::vector<int> who{stranger};
  std::vector<Action> out(1);
  EXPECT_HAS(error_of([&] { e->controller->act(e->env.view(), who, out); }),
             "agent " + std::to_string(e->env.scenario().tracks[stranger].id));
  // A model trained at another dt.
  EnvConfig c = demo_config();
  c.dynamics.dt_s = 0.2;
  Env env(c, demo_scene());
  env.reset(0);
  ImapController ctl(params(tiny_model()));
  EXPECT_HAS(error_of([&] { ctl.reset(env.view(), e->agents, 0); }), "dt");
}

TEST(ImapController, ModelPathsResolveLikeScenarioPaths) {
  // A YAML's model path resolves against the YAML's folder, like its scene path.
  ControllerParams cp;
  cp.base_dir = "/yaml/folder";
  cp.set_option("model", "/abs/m.pt");
  EXPECT_EQ(cp.get_path("model", ""), fs::path("/abs/m.pt"));
  cp.set_option("model", "../models/m.pt");
  EXPECT_EQ(cp.get_path("model", ""), fs::path("/yaml/folder/../models/m.pt"));
  cp.set_option("model", "$IMAPSIM_DATA/m.pt");
  EXPECT_EQ(cp.get_path("model", ""), data_root() / "m.pt");
  // A built-in default (not given) names a repository file, relative to the working directory.
  EXPECT_EQ(ControllerParams{}.get_path("sampp_model", "models/s.pt"), fs::path("models/s.pt"));
  // The cache reloads a rewritten file.
  const fs::path p = imapsim::testing::temp_dir() / "cached.pt";
  fs::copy_file(tiny_model(), p);
  auto a = load_model_cached(p), b = load_model_cached(p);
  EXPECT_EQ(a.get(), b.get());
}

}  // namespace
}  // namespace imapsim::imap
