#include "env/env.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "env/collision/collision_checker.h"
#include "env/core/error.h"
#include "env/sensors/range_sensor.h"
#include "env/step.h"
#include "env/step_workspace.h"

namespace imapsim {

namespace {

std::string describe_action(const Action& a) {
  return detail::concat("accel_mps2=", a.accel_mps2, ", yaw_rate_radps=", a.yaw_rate_radps);
}

// Erases the entries whose key is not in `ids` (sorted), keeping the others' storage.
template <typename T>
void keep_only(AgentMap<T>& map, const std::vector<AgentId>& ids) {
  auto want = ids.begin();
  for (auto it = map.begin(); it != map.end();) {
    while (want != ids.end() && *want < it->first) ++want;
    if (want != ids.end() && *want == it->first) ++it;
    else it = map.erase(it);
  }
}

}  // namespace

Env::Env(std::shared_ptr<const SceneModel> model) : model_(std::move(model)) {
  IMAPSIM_CHECK(model_ != nullptr, "Env: no scene model");
  workspace_ = std::make_unique<StepWorkspace>(*model_);
  rng_.seed(model_->config().seed);
  seed_ = model_->config().seed;
  possible_agents_ = model_->simulated_at(model_->config().start_step);
}

Env::Env(EnvConfig config, Scenario scenario) : Env(SceneModel::compile(std::move(config), std::move(scenario))) {}

Env::~Env() = default;
Env::Env(Env&&) noexcept = default;
Env& Env::operator=(Env&&) noexcept = default;

const EnvState& Env::state() const {
  if (history_.empty()) IMAPSIM_FAIL("Env: call reset() before reading the state");
  return history_.back();
}

WorldView Env::view() const {
  if (history_.empty()) IMAPSIM_FAIL("Env: call reset() before view()");
  return WorldView{model_->scenario(), model_->config().dynamics, history_, history_.front().step};
}

int Env::track_index(AgentId id) const { return model_->track_index(id); }

const BoxSpace& Env::observation_space(AgentId id) const {
  track_index(id);
  return model_->observation_space();
}

const BoxSpace& Env::action_space(AgentId id) const {
  track_index(id);
  return model_->action_space();
}

bool Env::done() const {
  if (history_.empty()) return true;
  const EnvState& st = history_.back();
  return st.step >= st.end_step || (!possible_agents_.empty() && agents_.empty());
}

void Env::observe(AgentId id, Observation& out) {
  const ObservationBuilder& observer = model_->observer();
  StepWorkspace& ws = *workspace_;
  out.resize(observer.config().size());
  const int i = model_->track_index(id);
  ws.ranges.resize(observer.config().lidar_rays);
  if (ws.lidar) {
    const AgentState& a = history_.back().agents[i];
    ws.ranges_m.resize(ws.ranges.size());
    ws.lidar->scan(a.position(), a.heading_rad(), i, ws.ranges_m);
    std::copy(ws.ranges_m.begin(), ws.ranges_m.end(), ws.ranges.begin());
  }
  observer.build(history_.back(), i, ws.ranges, out, ws.observation);
}

void Env::update_lidar() {
  StepWorkspace& ws = *workspace_;
  if (!ws.lidar) return;
  const EnvState& st = history_.back();
  ws.boxes.resize(st.agents.size());
  for (std::size_t i = 0; i < st.agents.size(); ++i)
    if (st.present[i]) ws.boxes[i] = agent_box(model_->scenario(), static_cast<int>(i), st.agents[i]);
  ws.lidar->update(ws.boxes, st.present);
}

double Env::ego_nearest_distance() const {
  const EnvState& st = history_.back();
  const Scenario& s = model_->scenario();
  const int e = s.ego_index;
  if (!st.present[e]) return std::numeric_limits<double>::infinity();
  const Track& ego = s.tracks[e];
  const double ego_r = 0.5 * std::hypot(ego.length_m, ego.width_m);
  double best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < static_cast<int>(st.present.size()); ++j) {
    if (j == e || !st.present[j]) continue;
    const Track& t = s.tracks[j];
    // Circumscribed circles bound the box distance from below: skip FCL when it cannot win.
    const double lower = (st.agents[j].position() - st.agents[e].position()).norm() - ego_r -
                         0.5 * std::hypot(t.length_m, t.width_m);
    if (lower >= best) continue;
    best = std::min(best, workspace_->checker.distance(e, j));
  }
  return best;
}

ResetResult Env::reset(std::optional<std::uint64_t> seed, const ResetOptions& options) {
  if (closed_) IMAPSIM_FAIL("Env: reset() after close()");
  if (seed) {
    seed_ = *seed;
    rng_.seed(*seed);
  }
  const int start = options.start_step.value_or(model_->config().start_step);
  EnvState st = initial_state(*model_, start, options.initial_position_noise_m, rng_, *workspace_);
  possible_agents_ = model_->simulated_at(start);
  agents_ = possible_agents_;
  history_.clear();
  history_.reserve(st.end_step - start + 1);
  history_.push_back(std::move(st));
  ego_nearest_m_.assign(1, ego_nearest_distance());
  update_lidar();

  ResetResult out;
  const EnvState& now = history_.back();
  for (AgentId id : agents_) {
    const int i = model_->track_index(id);
    observe(id, out.observations[id]);
    AgentInfo& info = out.infos[id];
    info.step = start;
    info.collided = now.collided[i];
    info.offroad = now.offroad[i];
  }
  return out;
}

StepResult Env::step(const AgentMap<Action>& actions) {
  StepResult out;
  step(actions, out);
  return out;
}

void Env::step(const AgentMap<Action>& actions, StepResult& out) {
  if (closed_) IMAPSIM_FAIL("Env: step() after close()");
  if (history_.empty()) IMAPSIM_FAIL("Env: call reset() before step()");
  if (done()) IMAPSIM_FAIL("Env: step() after the episode ended; call reset()");
  const SceneModel& m = *model_;
  const Scenario& s = m.scenario();

  for (const auto& [id, a] : actions) {
    if (!std::binary_search(agents_.begin(), agents_.end(), id)) {
      const std::optional<int> index = m.find_track(id);
      if (!index) IMAPSIM_FAIL("step: unknown agent id ", id, " (scene ", s.name, ")");
      IMAPSIM_FAIL("step: agent ", id, " is not live (", m.replayed()[*index] ? "it is log-replayed" : "it has finished or never existed", ")");
    }
    if (!std::isfinite(a.accel_mps2) || !std::isfinite(a.yaw_rate_radps))
      IMAPSIM_FAIL("step: agent ", id, " has a non-finite action (", describe_action(a), ")");
  }
  for (AgentId id : agents_)
    if (!actions.count(id)) IMAPSIM_FAIL("step: no action for live agent ", id);

  std::vector<Action>& requested = workspace_->requested;
  requested.assign(m.num_tracks(), Action{});
  for (const auto& [id, a] : actions) requested[m.track_index(id)] = a;
  StepOutcome outcome = evaluate_step(m, history_.back(), requested, *workspace_);
  history_.push_back(std::move(outcome.next));
  ego_nearest_m_.push_back(ego_nearest_distance());
  update_lidar();
  const EnvState& st = history_.back();

  // Entries of agents that were live before this step stay (their buffers are reused); any other
  // entry a reused result carries is dropped.
  keep_only(out.observations, agents_);
  keep_only(out.rewards, agents_);
  keep_only(out.terminated, agents_);
  keep_only(out.truncated, agents_);
  keep_only(out.infos, agents_);
  std::vector<AgentId>& still_live = workspace_->still_live;
  still_live.clear();
  for (AgentId id : agents_) {
    const int i = m.track_index(id);
    const EndReason reason = outcome.end_reasons[i];
    AgentInfo& info = out.infos[id];
    info.step = st.step;
    info.action_clipped = outcome.clipped[i];
    info.applied_action = st.actions[i];
    info.collided = st.collided[i];
    info.offroad = st.offroad[i];
    info.collided_with.clear();
    info.extra.clear();
    for (const auto& [p, q] : st.collision_pairs)
      if (p == i || q == i) info.collided_with.push_back(s.tracks[p == i ? q : p].id);
    info.end_reason = end_reason_name(reason);
    out.rewards[id] = outcome.rewards[i];
    out.terminated[id] = is_termination(reason);
    out.truncated[id] = is_truncation(reason);
    observe(id, out.observations[id]);
    if (reason == EndReason::kNone) still_live.push_back(id);
  }
  agents_.swap(still_live);
}

void Env::close() { closed_ = true; }

void Env::set_renderer(std::unique_ptr<FrameRenderer> renderer) { renderer_ = std::move(renderer); }

SceneDrawing Env::drawing() const {
  const Scenario& s = model_->scenario();
  SceneDrawing d = describe_scene(s, state(), model_->roles(), s.ego_index);
  d.time_s = (static_cast<int>(history_.size()) - 1) * s.dt_s;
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
  const SceneModel& m = *model_;
  MetricsSelection sel;
  sel.ego_index = m.ego_index();
  sel.others = m.others();
  sel.simulated.resize(m.replayed().size());
  for (std::size_t i = 0; i < m.replayed().size(); ++i) sel.simulated[i] = !m.replayed()[i];
  sel.ego_nearest_m = ego_nearest_m_;
  EpisodeMetrics metrics = compute_metrics(m.scenario(), history_, sel);
  metrics.scenario = m.config().name.empty() ? m.scenario().name : m.config().name;
  return metrics;
}

}  // namespace imapsim
