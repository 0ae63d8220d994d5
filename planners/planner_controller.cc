#include "planners/planner_controller.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "agents/imap/imap_controller.h"
#include "agents/registry.h"
#include "env/core/error.h"
#include "planners/ego_rollout.h"
#include "planners/planner_tables.h"
#include "planners/reference_path.h"
#include "planners/road_tensors.h"

namespace imapsim::planners {

namespace {

// Positions [..., H, >=2] in the planning frame -> one point list per leading row, scene frame.
std::vector<std::vector<Vec2>> scene_paths(const torch::Tensor& xy, const Se2& planning_frame) {
  const Se2 to_scene = planning_frame.inverse();
  const auto c = xy.narrow(-1, 0, 2).reshape({-1, xy.size(-2), 2}).to(torch::kFloat64).contiguous();
  const auto acc = c.accessor<double, 3>();
  std::vector<std::vector<Vec2>> out(static_cast<std::size_t>(c.size(0)));
  for (long i = 0; i < c.size(0); ++i)
    for (long k = 0; k < c.size(1); ++k) out[i].push_back(to_scene.apply({acc[i][k][0], acc[i][k][1]}));
  return out;
}

void read_weights(const ControllerParams& p, RewardWeights& w) {
  const auto get = [&](const char* key, double& v) { v = p.get(std::string("reward.") + key, v); };
  get("proximity", w.proximity);
  get("min_distance_m", w.min_distance_m);
  get("heading", w.heading);
  get("accel", w.accel);
  get("yaw_rate", w.yaw_rate);
  get("lane", w.lane);
  get("collision", w.collision);
  get("offroad", w.offroad);
  get("speed", w.speed);
  get("adversarial_speed", w.adversarial_speed);
  w.target_speed_mps = p.get("target_speed_mps", w.target_speed_mps);
}

}  // namespace

PlannerControllerConfig planner_config_from(const std::string& name, const ControllerParams& p) {
  PlannerControllerConfig c;
  const std::string who = name + " controller";
  c.algorithm = name;
  const AlgorithmKind* algorithm = nullptr;
  for (const AlgorithmKind& a : planning_algorithms())
    if (a.name == name) algorithm = &a;
  if (!algorithm) IMAPSIM_FAIL("planner controller: unknown algorithm '", name, "' (ilf_mpc, ibr_mpc, mpc)");
  const auto& accepted = algorithm->predictors;
  c.predictor = p.get_option("predictor", std::string(accepted.front()));
  if (std::find(accepted.begin(), accepted.end(), c.predictor) == accepted.end()) {
    if (accepted.size() == 1)
      IMAPSIM_FAIL(who, ": parameter 'predictor' must be '", accepted.front(),
                   "' (the interactive planners roll out the IMAP policy); use controller 'mpc' with predictor '",
                   c.predictor, "' for a non-interactive planner");
    std::string names;
    for (std::size_t i = 0; i < accepted.size(); ++i)
      names += (i == 0 ? "" : i + 1 == accepted.size() ? " or " : ", ") + std::string(accepted[i]);
    IMAPSIM_FAIL(who, ": parameter 'predictor' must be ", names, ", got '", c.predictor, "'");
  }
  c.model = p.get_path("model", "models/imap_map.pt");
  c.sampp_model = p.get_path("sampp_model", "models/sampp_plan.pt");
  c.mpc.horizon = p.get_int("horizon", c.mpc.horizon);
  c.mpc.cem.samples = p.get_int("samples", c.mpc.cem.samples);
  c.mpc.cem.elites = p.get_int("elites", c.mpc.cem.elites);
  c.mpc.cem.init_std_accel_mps2 = p.get("init_std_accel", c.mpc.cem.init_std_accel_mps2);
  c.mpc.cem.init_std_yaw_rate_radps = p.get("init_std_yaw_rate", c.mpc.cem.init_std_yaw_rate_radps);
  c.mpc.cem.include_mean = p.get_bool("include_mean", true);
  c.mpc.reference_guess = p.get_bool("reference_guess", c.mpc.reference_guess);
  c.mpc.keep_best_sample = p.get_bool("keep_best_sample", c.mpc.keep_best_sample);
  c.iterations = p.get_int("iterations", c.iterations);
  c.cem_iterations = p.get_int("cem_iterations", c.cem_iterations);
  c.replan_every = p.get_int("replan_every", c.replan_every);
  c.max_agents = p.get_int("max_agents", c.max_agents);
  c.agent_radius_m = p.get("agent_radius_m", c.agent_radius_m);
  c.drawn_samples = p.get_int("drawn_samples", c.drawn_samples);
  read_weights(p, c.mpc.weights);

  const std::string ref = p.get_option("reference", "route");
  if (ref == "route") c.task.reference = ReferenceKind::kRoute;
  else if (ref == "lane") c.task.reference = ReferenceKind::kLane;
  else if (ref == "none") c.task.reference = ReferenceKind::kNone;
  else IMAPSIM_FAIL(who, ": parameter 'reference' must be route, lane or none, got '", ref, "'");
  if (c.task.reference == ReferenceKind::kLane) {
    if (!p.has("lane_x") || !p.has("lane_y"))
      IMAPSIM_FAIL(who, ": reference 'lane' needs lane_x and lane_y (a point on the target lane, scene frame, m)");
    c.task.lane_point_m = {p.get("lane_x", 0.0), p.get("lane_y", 0.0)};
  }
  const std::string heading = p.get_option("target_heading", "reference");
  if (heading == "reference") c.task.heading = HeadingTarget::kReference;
  else if (heading == "none") c.task.heading = HeadingTarget::kNone;
  else IMAPSIM_FAIL(who, ": parameter 'target_heading' must be reference or none, got '", heading, "'");
  if (p.has("adversarial_target")) c.task.adversarial_target = static_cast<std::int64_t>(p.get("adversarial_target", -1.0));

  const auto positive = [&](const char* key, int v) {
    if (v < 1) IMAPSIM_FAIL(who, ": parameter '", key, "' must be >= 1, got ", v);
  };
  positive("horizon", c.mpc.horizon), positive("samples", c.mpc.cem.samples), positive("elites", c.mpc.cem.elites);
  positive("iterations", c.iterations), positive("cem_iterations", c.cem_iterations);
  positive("replan_every", c.replan_every), positive("max_agents", c.max_agents);
  if (c.replan_every > c.mpc.horizon)
    IMAPSIM_FAIL(who, ": replan_every (", c.replan_every, ") must not exceed the horizon (", c.mpc.horizon, ")");
  if (c.mpc.cem.elites > c.mpc.cem.samples)
    IMAPSIM_FAIL(who, ": elites (", c.mpc.cem.elites, ") must not exceed samples (", c.mpc.cem.samples, ")");
  if (!(c.agent_radius_m >= 0.0)) IMAPSIM_FAIL(who, ": agent_radius_m must be >= 0");
  return c;
}

void resolve_reference(PlanningTask& task, const Scenario& sc, int ego, int start_step) {
  task.reference_m.clear();
  if (task.reference == ReferenceKind::kNone) return;
  IMAPSIM_CHECK(ego >= 0 && ego < static_cast<int>(sc.tracks.size()), "reference: ego index ", ego);
  if (task.reference == ReferenceKind::kRoute) {
    task.reference_m = logged_route(sc.tracks[ego], start_step);
  } else {
    try {
      task.reference_m = lane_chain(sc.road_graph, task.lane_point_m);
    } catch (const Error& e) {
      IMAPSIM_FAIL(sc.name, ": lane_x/lane_y: ", e.what());
    }
  }
}

void register_planner_controllers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const AlgorithmKind& a : planning_algorithms()) {
      const std::string n(a.name);
      register_controller(n, [n](const ControllerParams& p) {
        return std::unique_ptr<Controller>(new PlannerController(planner_config_from(n, p)));
      });
    }
  });
}

PlannerController::PlannerController(PlannerControllerConfig config) : config_(std::move(config)) {
  // Loaded once, at construction (so a missing model fails before the episode).
  predictor_kind_ = &planning_predictor(config_.predictor);
  predictor_dt_s_ = config_.mpc.cem.dynamics.dt_s;
  predictor_ = make_planning_predictor(*predictor_kind_, config_, predictor_dt_s_);
}

std::unique_ptr<Planner> PlannerController::make_planner(std::uint64_t seed) const {
  MpcConfig mpc = config_.mpc;
  mpc.seed = seed;
  return planning_algorithm(config_.algorithm).make(config_, mpc, predictor_);
}

void PlannerController::reset(const WorldView& world, std::span<const int> agents, std::uint64_t seed) {
  const Scenario& sc = world.scenario;
  if (agents.size() != 1 || agents[0] != sc.ego_index)
    IMAPSIM_FAIL(config_.algorithm, " controller: a planner drives the scenario's ego only (assign it to agents.ego), got ",
                 agents.size(), " agents");
  ego_ = agents[0];
  config_.mpc.cem.dynamics = world.dynamics;
  if (world.dynamics.dt_s != predictor_dt_s_) {
    predictor_dt_s_ = world.dynamics.dt_s;
    predictor_ = make_planning_predictor(*predictor_kind_, config_, predictor_dt_s_);
  }
  SceneBuildOptions o;
  o.max_agents = config_.max_agents;
  o.agent_radius_m = config_.agent_radius_m;
  o.future_steps = std::max(config_.mpc.horizon, 30);
  shape_planning_scene(*predictor_kind_, *predictor_, config_, o);
  builder_ = std::make_unique<PlanningSceneBuilder>(sc, o);
  resolve_reference(config_.task, sc, ego_, world.now().step);
  planner_ = make_planner(seed);
  plan_ = PlanResult{};
  executed_ = 0;
  planned_now_ = false;
  curves_.clear();
}

PlanningProblem PlannerController::problem(const WorldView& world) {
  PlanningProblem p;
  p.scene = builder_->build(world, ego_);
  const Se2& frame = builder_->frame();
  const AgentState& ego = world.now().agents[ego_];
  const Vec2 pos = ego.position();
  const auto& ref = config_.task.reference_m;
  if (!ref.empty()) {
    // Only the part of the reference the horizon can reach (the lane term is M x H x P).
    const double reach = std::fabs(ego.speed_mps) * config_.mpc.horizon * world.dynamics.dt_s + 40.0;
    std::vector<Vec2> near;
    for (const Vec2& q : ref)
      if ((q - pos).norm() <= reach) near.push_back(q);
    if (near.size() < 2) near.assign(ref.end() - 2, ref.end());
    p.reward.reference = polyline_tensor(near, frame);
    if (config_.task.heading == HeadingTarget::kReference) {
      const double ahead = std::max(10.0, std::fabs(ego.speed_mps) * config_.mpc.horizon * world.dynamics.dt_s);
      const Vec2 probe = pos + ahead * Vec2{std::cos(ego.heading_rad()), std::sin(ego.heading_rad())};
      p.reward.target_heading_rad = wrap_angle(heading_at(ref, probe) - ego.heading_rad());
    }
  }
  p.reward.road_edge_field = road_edge_field(world.scenario.road_graph, pos, frame);
  p.reward.adversarial_target = -1;
  if (config_.task.adversarial_target) {
    const auto& rows = builder_->rows();
    for (std::size_t k = 1; k < rows.size(); ++k)
      if (world.scenario.tracks[rows[k]].id == *config_.task.adversarial_target)
        p.reward.adversarial_target = static_cast<int>(k);
  }
  return p;
}

void PlannerController::act(const WorldView& world, std::span<const int> agents, std::span<Action> out) {
  IMAPSIM_CHECK(out.size() == agents.size(), config_.algorithm, ": ", out.size(), " actions for ", agents.size(), " agents");
  if (agents.empty()) return;
  if (agents.size() != 1 || agents[0] != ego_)
    IMAPSIM_FAIL(config_.algorithm, " controller: asked for agents other than the ego it was reset with");
  c10::InferenceMode guard;
  planned_now_ = false;
  if (!plan_.actions.defined() || executed_ >= config_.replan_every) {
    const auto warm = plan_.actions.defined() ? shift_plan(plan_.actions, executed_) : torch::Tensor();
    PlanningProblem p = problem(world);
    plan_ = planner_->plan(p, warm);
    plan_frame_ = builder_->frame();
    plan_rows_.clear();
    for (int i : builder_->rows()) plan_rows_.push_back(world.scenario.tracks[i].id);
    executed_ = 0;
    planned_now_ = true;
    curves_.push_back(plan_.record.elite_mean_rewards());
    sample_paths_.clear();
    if (plan_.last_samples.defined() && config_.drawn_samples > 0) {
      const long m = std::min<long>(config_.drawn_samples, plan_.last_samples.size(0));
      const auto states = rollout_ego(p.scene.ego_state0(), plan_.last_samples.narrow(0, 0, m), world.dynamics);
      sample_paths_ = scene_paths(states, plan_frame_);
    }
  }
  const auto a = plan_.actions[executed_];
  out[0] = Action{a[0].item<double>(), a[1].item<double>()};
  ++executed_;
}

void PlannerController::stats(std::map<std::string, double>& out) const {
  if (!plan_.actions.defined()) return;
  out["planned"] = planned_now_ ? 1.0 : 0.0;
  if (!planned_now_) return;
  out["plan_time_s"] = plan_.wall_s;
  out["plan_reward"] = plan_.total_reward();
  out["cem_iterations"] = static_cast<double>(plan_.record.iterations.size());
  out["iterations_to_1pct"] = iterations_to_within(plan_.record.elite_mean_rewards(), 0.01);
  out["predictor_rows"] = static_cast<double>(plan_.predictor_rows);
}

void PlannerController::overlays(std::vector<TrajectoryOverlay>& out) const {
  if (!plan_.actions.defined()) return;
  const auto points = [&](const torch::Tensor& xy) { return scene_paths(xy, plan_frame_).front(); };
  // The remaining part of the plan: what the ego is about to do.
  const long from = std::max(0, executed_ - 1);
  const long h = plan_.ego_states.size(0);
  TrajectoryOverlay plan;
  plan.kind = OverlayKind::kEgoPlan;
  plan.points_m = points(plan_.ego_states.narrow(0, from, h - from));
  if (!plan_rows_.empty()) plan.track_id = plan_rows_[0];
  out.push_back(std::move(plan));
  const auto& pred = plan_.prediction;
  if (pred.states.defined()) {
    const auto mask = pred.mask[0];  // [A, H]
    for (long k = 1; k < pred.states.size(1) && k < static_cast<long>(plan_rows_.size()); ++k) {
      if (mask[k][from].item<float>() < 0.5f) continue;
      TrajectoryOverlay o;
      o.kind = OverlayKind::kPrediction;
      o.points_m = points(pred.states[0][k].narrow(0, from, h - from));
      o.track_id = plan_rows_[k];
      out.push_back(std::move(o));
    }
  }
  for (const auto& s : sample_paths_) {
    TrajectoryOverlay o;
    o.kind = OverlayKind::kCemSample;
    o.points_m = s;
    out.push_back(o);
  }
}

}  // namespace imapsim::planners
