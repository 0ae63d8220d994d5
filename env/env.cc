#include "env/env.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "env/collision/collision_checker.h"
#include "env/core/error.h"
#include "env/io/scenario_loader.h"
#include "env/sensors/range_sensor.h"
#include "env/step.h"

namespace imapsim {

namespace {

Scenario load_one(const std::string& spec) {
  std::vector<Scenario> scenes = load_scenarios(spec);
  if (scenes.size() != 1)
    IMAPSIM_FAIL(spec, ": holds ", scenes.size(), " scenes; name one (FILE.tfrecord:INDEX or FILE.tfrecord@ID)");
  return std::move(scenes.front());
}

std::string describe_action(const Action& a) {
  return detail::concat("accel_mps2=", a.accel_mps2, ", yaw_rate_radps=", a.yaw_rate_radps);
}

}  // namespace

Env::Env(EnvConfig config) : Env(config, load_one(config.scene)) {}

Env::Env(EnvConfig config, Scenario scenario) : config_(std::move(config)) {
  if (scenario.ego_index < 0) choose_ego(scenario);
  const int start = config_.start_step;
  if (start < 0 || start >= scenario.num_steps - 1)
    IMAPSIM_FAIL(scenario.source, ": start_step ", start, " is outside the log (", scenario.num_steps,
                 " steps; an episode needs at least one step after the start)");
  if (!scenario.ego().valid_at(start))
    IMAPSIM_FAIL(scenario.source, ": the ego (track ", scenario.ego().id, ") is not valid at start_step ", start);
  if (config_.recenter) transform_scenario(scenario, ego_frame(scenario, start));
  scenario_ = std::make_shared<const Scenario>(std::move(scenario));
  setup();
}

Env::~Env() = default;
Env::Env(Env&&) noexcept = default;
Env& Env::operator=(Env&&) noexcept = default;

void Env::setup() {
  const Scenario& s = *scenario_;
  const int n = static_cast<int>(s.tracks.size());
  const int start = config_.start_step;
  const AgentAssignment& rules = config_.agents;
  for (int i = 0; i < n; ++i) {
    if (!index_of_.emplace(s.tracks[i].id, i).second)
      IMAPSIM_FAIL(s.source, ": two tracks share the id ", s.tracks[i].id);
  }
  for (const auto& [id, spec] : rules.overrides)
    if (!index_of_.count(id))
      IMAPSIM_FAIL(config_.name, ": agents.overrides names agent id ", id, ", which scene ", s.name, " does not have");

  assignment_.assign(n, rules.rest);
  const Vec2 ego_p = s.ego().position_m[start];
  for (int i = 0; i < n; ++i) {
    const Track& t = s.tracks[i];
    if (i == s.ego_index) {
      assignment_[i] = rules.ego;
    } else if (auto o = rules.overrides.find(t.id); o != rules.overrides.end()) {
      assignment_[i] = o->second;
      if (o->second.name != kLogReplay) others_.push_back(i);
    } else if (t.valid_at(start) &&
               std::find(rules.others_types.begin(), rules.others_types.end(), t.type) != rules.others_types.end() &&
               (t.position_m[start] - ego_p).norm() <= rules.others_radius_m) {
      assignment_[i] = rules.others;
      others_.push_back(i);
    }
  }
  roles_.resize(n);
  for (int i = 0; i < n; ++i) roles_[i] = assignment_[i].name;
  replayed_.resize(n);
  for (int i = 0; i < n; ++i) replayed_[i] = assignment_[i].name == kLogReplay;

  checker_ = std::make_unique<CollisionChecker>(s.road_graph);
  observer_ = std::make_unique<ObservationBuilder>(s, config_.observation);
  if (config_.observation.lidar_rays > 0) {
    RangeSensorConfig lidar;
    lidar.num_rays = config_.observation.lidar_rays;
    lidar.max_range_m = config_.observation.lidar_range_m;
    lidar_ = std::make_unique<RangeSensor>(s.road_graph, lidar);
  }
  observation_space_ = imapsim::observation_space(config_.observation);
  action_space_ = imapsim::action_space(config_.dynamics);
  rng_.seed(config_.seed);
  seed_ = config_.seed;
  possible_agents_ = simulated_at(start);
}

std::vector<AgentId> Env::simulated_at(int step) const {
  std::vector<AgentId> ids;
  for (std::size_t i = 0; i < replayed_.size(); ++i)
    if (!replayed_[i] && scenario_->tracks[i].valid_at(step)) ids.push_back(scenario_->tracks[i].id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

const EnvState& Env::state() const {
  if (history_.empty()) IMAPSIM_FAIL("Env: call reset() before reading the state");
  return history_.back();
}

WorldView Env::view() const {
  if (history_.empty()) IMAPSIM_FAIL("Env: call reset() before view()");
  return WorldView{*scenario_, config_.dynamics, history_, history_.front().step};
}

int Env::track_index(AgentId id) const {
  const auto it = index_of_.find(id);
  if (it == index_of_.end()) IMAPSIM_FAIL("unknown agent id ", id, " (scene ", scenario_->name, ")");
  return it->second;
}

const BoxSpace& Env::observation_space(AgentId id) const {
  track_index(id);
  return observation_space_;
}

const BoxSpace& Env::action_space(AgentId id) const {
  track_index(id);
  return action_space_;
}

bool Env::done() const { return history_.empty() || time_up_ || (!possible_agents_.empty() && agents_.empty()); }

void Env::observe(AgentId id, Observation& out) const {
  out.resize(observer_->config().size());
  const int i = index_of_.at(id);
  thread_local std::vector<float> ranges;
  thread_local std::vector<double> ranges_m;
  ranges.resize(observer_->config().lidar_rays);
  if (lidar_) {
    const AgentState& a = history_.back().agents[i];
    ranges_m.resize(ranges.size());
    lidar_->scan(a.position(), a.heading_rad(), i, ranges_m);
    std::copy(ranges_m.begin(), ranges_m.end(), ranges.begin());
  }
  observer_->build(history_.back(), i, ranges, out);
}

void Env::update_lidar() {
  if (!lidar_) return;
  const EnvState& st = history_.back();
  thread_local std::vector<OrientedBox> boxes;
  boxes.resize(st.agents.size());
  for (std::size_t i = 0; i < st.agents.size(); ++i)
    if (st.present[i]) boxes[i] = agent_box(*scenario_, static_cast<int>(i), st.agents[i]);
  lidar_->update(boxes, st.present);
}

double Env::ego_nearest_distance() const {
  const EnvState& st = history_.back();
  const int e = scenario_->ego_index;
  if (!st.present[e]) return std::numeric_limits<double>::infinity();
  const Track& ego = scenario_->tracks[e];
  const double ego_r = 0.5 * std::hypot(ego.length_m, ego.width_m);
  double best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < static_cast<int>(st.present.size()); ++j) {
    if (j == e || !st.present[j]) continue;
    const Track& t = scenario_->tracks[j];
    // Circumscribed circles bound the box distance from below: skip FCL when it cannot win.
    const double lower = (st.agents[j].position() - st.agents[e].position()).norm() - ego_r -
                         0.5 * std::hypot(t.length_m, t.width_m);
    if (lower >= best) continue;
    best = std::min(best, checker_->distance(e, j));
  }
  return best;
}

ResetResult Env::reset(std::optional<std::uint64_t> seed, const ResetOptions& options) {
  if (closed_) IMAPSIM_FAIL("Env: reset() after close()");
  if (seed) {
    seed_ = *seed;
    rng_.seed(*seed);
  }
  const Scenario& s = *scenario_;
  const int start = options.start_step.value_or(config_.start_step);
  if (start < 0 || start >= s.num_steps - 1)
    IMAPSIM_FAIL(s.source, ": start_step ", start, " is outside the log (", s.num_steps, " steps)");
  if (!std::isfinite(options.initial_position_noise_m) || options.initial_position_noise_m < 0)
    IMAPSIM_FAIL("reset: initial_position_noise_m must be finite and >= 0, got ", options.initial_position_noise_m);
  end_step_ = std::min(start + config_.episode_steps, s.num_steps - 1);
  time_up_ = false;

  EnvState st = log_state(s, start);
  const int n = static_cast<int>(s.tracks.size());
  possible_agents_ = simulated_at(start);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    if (replayed_[i] || !st.present[i]) continue;
    if (options.initial_position_noise_m > 0) {
      st.agents[i].x_m += options.initial_position_noise_m * noise(rng_);
      st.agents[i].y_m += options.initial_position_noise_m * noise(rng_);
    }
  }
  agents_ = possible_agents_;
  detect_collisions(s, *checker_, st);
  history_.clear();
  history_.reserve(end_step_ - start + 1);
  history_.push_back(std::move(st));
  ego_nearest_m_.assign(1, ego_nearest_distance());
  update_lidar();
  paths_.clear();
  path_progress_.assign(n, 0.0);
  paths_.reserve(n);
  for (int i = 0; i < n; ++i) paths_.emplace_back(s.tracks[i], start);
  for (AgentId id : agents_) {
    const int i = index_of_.at(id);
    path_progress_[i] = paths_[i].progress(history_.back().agents[i].position());
  }

  ResetResult out;
  for (AgentId id : agents_) {
    observe(id, out.observations[id]);
    AgentInfo& info = out.infos[id];
    info.step = start;
    info.collided = history_.back().collided[index_of_.at(id)];
    info.offroad = history_.back().offroad[index_of_.at(id)];
  }
  return out;
}

StepResult Env::step(const AgentMap<Action>& actions) {
  if (closed_) IMAPSIM_FAIL("Env: step() after close()");
  if (history_.empty()) IMAPSIM_FAIL("Env: call reset() before step()");
  if (done()) IMAPSIM_FAIL("Env: step() after the episode ended; call reset()");
  const Scenario& s = *scenario_;
  const int n = static_cast<int>(s.tracks.size());

  for (const auto& [id, a] : actions) {
    if (!std::binary_search(agents_.begin(), agents_.end(), id)) {
      const auto it = index_of_.find(id);
      if (it == index_of_.end()) IMAPSIM_FAIL("step: unknown agent id ", id, " (scene ", s.name, ")");
      IMAPSIM_FAIL("step: agent ", id, " is not live (", replayed_[it->second] ? "it is log-replayed" : "it has finished or never existed", ")");
    }
    if (!std::isfinite(a.accel_mps2) || !std::isfinite(a.yaw_rate_radps))
      IMAPSIM_FAIL("step: agent ", id, " has a non-finite action (", describe_action(a), ")");
  }
  for (AgentId id : agents_)
    if (!actions.count(id)) IMAPSIM_FAIL("step: no action for live agent ", id);

  thread_local std::vector<Action> applied;
  thread_local std::vector<std::uint8_t> clipped;
  applied.assign(n, Action{});
  clipped.assign(n, 0);
  for (const auto& [id, a] : actions) {
    const int i = index_of_.at(id);
    applied[i] = a;
    clipped[i] = clip_action(applied[i], config_.dynamics);
  }

  EnvState next;
  advance(s, replayed_, history_.back(), applied, config_.dynamics, next);
  // Finished agents leave the world: everyone that is not live and not replayed.
  thread_local std::vector<std::uint8_t> live;
  live.assign(n, 0);
  for (AgentId id : agents_) live[index_of_.at(id)] = 1;
  for (int i = 0; i < n; ++i)
    if (!replayed_[i] && !live[i]) next.present[i] = 0;
  detect_collisions(s, *checker_, next);
  history_.push_back(std::move(next));
  ego_nearest_m_.push_back(ego_nearest_distance());
  update_lidar();
  const EnvState& st = history_.back();
  time_up_ = st.step >= end_step_;
  const bool log_end = time_up_ && end_step_ == s.num_steps - 1 && end_step_ < history_.front().step + config_.episode_steps;

  StepResult out;
  const RewardConfig& w = config_.rewards;
  std::vector<AgentId> still_live;
  for (AgentId id : agents_) {
    const int i = index_of_.at(id);
    const Track& t = s.tracks[i];
    const AgentState& a = st.agents[i];
    const double progress = paths_[i].progress(a.position());
    double reward = w.progress * (progress - path_progress_[i]);
    path_progress_[i] = progress;
    reward += w.collision * st.collided[i] + w.offroad * st.offroad[i];
    reward += w.action_l2 * (applied[i].accel_mps2 * applied[i].accel_mps2 +
                             applied[i].yaw_rate_radps * applied[i].yaw_rate_radps);
    if (w.log_divergence != 0 && t.valid_at(st.step)) reward += w.log_divergence * (a.position() - t.position_m[st.step]).norm();

    AgentInfo& info = out.infos[id];
    info.step = st.step;
    info.action_clipped = clipped[i];
    info.applied_action = applied[i];
    info.collided = st.collided[i];
    info.offroad = st.offroad[i];
    for (const auto& [p, q] : st.collision_pairs)
      if (p == i || q == i) info.collided_with.push_back(s.tracks[p == i ? q : p].id);
    const bool term = (config_.termination.on_collision && info.collided) ||
                      (config_.termination.on_offroad && info.offroad);
    const bool trunc = !term && time_up_;
    if (term) info.end_reason = info.collided && config_.termination.on_collision ? "collision" : "offroad";
    if (trunc) info.end_reason = log_end ? "log_end" : "time_limit";
    out.rewards[id] = reward;
    out.terminated[id] = term;
    out.truncated[id] = trunc;
    observe(id, out.observations[id]);
    if (!term && !trunc) still_live.push_back(id);
  }
  agents_ = std::move(still_live);
  return out;
}

void Env::close() { closed_ = true; }

void Env::set_renderer(std::unique_ptr<FrameRenderer> renderer) { renderer_ = std::move(renderer); }

SceneDrawing Env::drawing() const {
  SceneDrawing d = describe_scene(*scenario_, state(), roles_, scenario_->ego_index);
  d.time_s = (static_cast<int>(history_.size()) - 1) * scenario_->dt_s;
  return d;
}

RgbImage Env::render() {
  if (closed_) IMAPSIM_FAIL("Env: render() after close()");
  if (history_.empty()) IMAPSIM_FAIL("Env: call reset() before render()");
  if (!renderer_) IMAPSIM_FAIL("Env: render() needs a renderer: call set_renderer() (e.g. with render/OsmesaRenderer)");
  return renderer_->render(drawing());
}

RgbImage Env::render(std::span<const TrajectoryOverlay> overlays) {
  if (closed_) IMAPSIM_FAIL("Env: render() after close()");
  if (history_.empty()) IMAPSIM_FAIL("Env: call reset() before render()");
  if (!renderer_) IMAPSIM_FAIL("Env: render() needs a renderer: call set_renderer() (e.g. with render/OsmesaRenderer)");
  SceneDrawing d = drawing();
  d.overlays.insert(d.overlays.end(), overlays.begin(), overlays.end());
  return renderer_->render(d);
}

EpisodeMetrics Env::metrics() const {
  if (history_.empty()) IMAPSIM_FAIL("Env: metrics() before reset()");
  MetricsSelection sel;
  sel.ego_index = scenario_->ego_index;
  sel.others = others_;
  sel.simulated.resize(replayed_.size());
  for (std::size_t i = 0; i < replayed_.size(); ++i) sel.simulated[i] = !replayed_[i];
  sel.ego_nearest_m = ego_nearest_m_;
  EpisodeMetrics m = compute_metrics(*scenario_, history_, sel);
  m.scenario = config_.name.empty() ? scenario_->name : config_.name;
  return m;
}

}  // namespace imapsim
