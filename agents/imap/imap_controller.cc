#include "agents/imap/imap_controller.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <tuple>

#include "learning/torch_unicycle.h"
#include "agents/registry.h"
#include "env/core/error.h"
#include "env/env_config.h"

namespace imapsim::imap {

namespace fs = std::filesystem;

namespace {

ActionMode parse_mode(const std::string& mode) {
  if (mode == "mean") return ActionMode::kMean;
  if (mode == "sample") return ActionMode::kSample;
  IMAPSIM_FAIL("imap controller: parameter 'mode' must be 'mean' or 'sample', got '", mode, "'");
}

ImapControllerConfig config_from(const ControllerParams& p) {
  ImapControllerConfig c;
  if (!p.has("model")) IMAPSIM_FAIL("imap controller: parameter 'model' (path of the model file) is required");
  const std::string spec = p.get_option("model", "");
  if (spec.empty()) IMAPSIM_FAIL("imap controller: parameter 'model' must not be empty");
  c.model = p.get_path("model", "");
  c.mode = parse_mode(p.get_option("mode", "mean"));
  if (p.has("max_agents")) c.max_agents = p.get_int("max_agents", 16);
  if (p.has("agent_radius_m")) c.agent_radius_m = p.get("agent_radius_m", 50.0);
  c.reanchor_steps = p.get_int("reanchor_steps", c.reanchor_steps);
  c.standstill_accel_mps2 = p.get("standstill_accel_mps2", c.standstill_accel_mps2);
  return c;
}

}  // namespace

void register_imap_controller() {
  static std::once_flag once;
  std::call_once(once, [] {
    register_controller("imap", [](const ControllerParams& p) {
      return std::unique_ptr<Controller>(new ImapController(p));
    });
  });
}

std::shared_ptr<const LoadedModel> load_model_cached(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    IMAPSIM_FAIL(path.string(), ": model file does not exist (working directory ", fs::current_path().string(), ")");
  const fs::path canonical = fs::canonical(path, ec);
  const auto key = std::make_tuple(ec ? path.string() : canonical.string(),
                                   fs::last_write_time(path, ec).time_since_epoch().count(),
                                   static_cast<std::uintmax_t>(fs::file_size(path, ec)));
  static std::mutex mutex;
  // Never destroyed: controllers may still hold models during static teardown.
  static auto* cache = new std::map<decltype(key), std::shared_ptr<const LoadedModel>>;
  std::lock_guard lock(mutex);
  if (auto it = cache->find(key); it != cache->end()) return it->second;
  auto model = std::make_shared<LoadedModel>(load_model(path));  // throws Error naming the file
  model->net->eval();
  (*cache)[key] = model;
  return model;
}

ImapController::ImapController(const ControllerParams& params) : ImapController(config_from(params)) {}

ImapController::ImapController(const ImapControllerConfig& c) : config_(c) {
  model_ = load_model_cached(c.model);
  net_ = model_->net;
  const std::string file = c.model.string();
  max_agents_ = c.max_agents.value_or(model_->window.max_agents);
  agent_radius_m_ = c.agent_radius_m.value_or(model_->window.agent_radius_m);
  if (max_agents_ < 1) IMAPSIM_FAIL("imap controller (", file, "): max_agents must be >= 1, got ", max_agents_);
  if (!(agent_radius_m_ >= 0.0))
    IMAPSIM_FAIL("imap controller (", file, "): agent_radius_m must be >= 0, got ", agent_radius_m_);
  if (!(c.standstill_accel_mps2 >= 0.0))
    IMAPSIM_FAIL("imap controller (", file, "): standstill_accel_mps2 must be >= 0 (0 = off), got ", c.standstill_accel_mps2);
  if (c.reanchor_steps < 0)
    IMAPSIM_FAIL("imap controller (", file, "): reanchor_steps must be >= 0 (0 = never), got ", c.reanchor_steps);
}

void ImapController::reset(const WorldView& world, std::span<const int> agents, std::uint64_t seed) {
  c10::InferenceMode guard;
  const Scenario& sc = world.scenario;
  const double model_dt = model_->config.dynamics.dt_s;
  if (std::fabs(world.dynamics.dt_s - model_dt) > 1e-9)
    IMAPSIM_FAIL("imap controller: ", config_.model.string(), " was trained at dt = ", model_dt,
                 " s, but the episode runs at dt = ", world.dynamics.dt_s, " s");
  const int n = static_cast<int>(sc.tracks.size());
  controlled_.assign(agents.begin(), agents.end());
  is_controlled_.assign(n, 0);
  for (int i : controlled_) {
    IMAPSIM_CHECK(i >= 0 && i < n, "imap controller: agent index ", i, " outside the scene's ", n, " tracks");
    is_controlled_[i] = 1;
  }
  segments_ = learning::split_map(sc.road_graph, model_->window.points_per_segment);
  generator_.reset();
  if (config_.mode == ActionMode::kSample) generator_ = at::detail::createCPUGenerator(seed);
  anchors_ = 0;
  anchor(world, world.now().step);
}

bool ImapController::state_at(const WorldView& world, int i, int t, float* out) const {
  return learning::put_world_state(world, i, t, frame_, out);
}

void ImapController::anchor(const WorldView& world, int t) {
  const Scenario& sc = world.scenario;
  const EnvState& now = world.now();
  IMAPSIM_CHECK(now.step == t, "imap controller: anchor at step ", t, " but the world is at step ", now.step);
  const int n = static_cast<int>(sc.tracks.size());

  int centre = -1;
  if (sc.ego_index >= 0 && now.present[sc.ego_index]) centre = sc.ego_index;
  for (std::size_t k = 0; centre < 0 && k < controlled_.size(); ++k)
    if (now.present[controlled_[k]]) centre = controlled_[k];

  slots_.clear();
  slot_of_.assign(n, -1);
  anchor_step_ = t;
  last_step_ = t - 1;
  ++anchors_;
  if (centre < 0) return;  // none of our agents is left: act() will not be asked for any

  // Agents: the centre, every present controlled agent, and context agents within the radius,
  // nearest to the centre first, up to max_agents (training's rule when only the centre is ours).
  std::vector<Vec2> positions(n);
  for (int i = 0; i < n; ++i) positions[i] = now.agents[i].position();
  int controlled_others = 0;
  for (int i : controlled_) controlled_others += (i != centre && now.present[i]) ? 1 : 0;
  int context_budget = std::max(0, max_agents_ - 1 - controlled_others);
  slots_.push_back(centre);
  for (int i : learning::nearest_others(positions, now.present, centre, std::numeric_limits<double>::infinity())) {
    if (is_controlled_[i]) {
      slots_.push_back(i);
    } else if (context_budget > 0 && (positions[i] - positions[centre]).norm() <= agent_radius_m_) {
      slots_.push_back(i);
      --context_budget;
    }
  }
  for (std::size_t k = 0; k < slots_.size(); ++k) slot_of_[slots_[k]] = static_cast<int>(k);
  frame_ = Se2::to_frame_of(now.agents[centre].position(), now.agents[centre].heading_rad());

  const learning::WindowConfig& w = model_->window;
  const long a = static_cast<long>(slots_.size()), h = w.history_steps;
  const long l = w.max_polylines, p = w.points_per_segment;
  attr_ = torch::zeros({1, a, learning::kAgentAttrDim});
  for (long k = 0; k < a; ++k) learning::put_attributes(sc.tracks[slots_[k]], attr_.data_ptr<float>() + k * learning::kAgentAttrDim);

  auto points = torch::zeros({1, l, p, learning::kMapPointDim});
  auto pmask = torch::zeros({1, l, p});
  std::vector<std::vector<Vec2>> anchors;
  for (int i : slots_) anchors.push_back(learning::path_anchors(positions[i], now.agents[i].heading_rad(), now.agents[i].speed_mps));
  const auto chosen = learning::select_segments(w.map_selection, segments_, anchors, w.map_radius_m, w.max_polylines);
  learning::put_map(sc, segments_, chosen, frame_, t, static_cast<int>(p), points.data_ptr<float>(), pmask.data_ptr<float>());
  map_ = net_->encode_map(points, pmask);

  // Teacher-forced history from h = 0 (encode_history's recurrence, one step at a time).
  hidden_ = net_->zero_hidden(1, a);
  auto states = torch::zeros({1, a, learning::kStateDim});
  auto mask = torch::zeros({1, a});
  for (int u = t - static_cast<int>(h); u < t; ++u) {
    states.zero_(), mask.zero_();
    float* s = states.data_ptr<float>();
    float* m = mask.data_ptr<float>();
    for (long k = 0; k < a; ++k) m[k] = state_at(world, slots_[k], u, s + k * learning::kStateDim) ? 1.0f : 0.0f;
    hidden_ = net_->step(states, attr_, mask, hidden_, map_).hidden;
  }
}

void ImapController::feed(const WorldView& world, int t) {
  const long a = static_cast<long>(slots_.size());
  auto states = torch::zeros({1, a, learning::kStateDim});
  auto mask = torch::zeros({1, a});
  float* s = states.data_ptr<float>();
  float* m = mask.data_ptr<float>();
  for (long k = 0; k < a; ++k) m[k] = state_at(world, slots_[k], t, s + k * learning::kStateDim) ? 1.0f : 0.0f;
  const PolicyStep out = net_->step(states, attr_, mask, hidden_, map_);
  hidden_ = out.hidden;
  actions_ = net_->action(out.mu, config_.mode, generator_).contiguous();
  last_step_ = t;
}

void ImapController::act(const WorldView& world, std::span<const int> agents, std::span<Action> out) {
  IMAPSIM_CHECK(out.size() == agents.size(), "imap controller: ", out.size(), " actions for ", agents.size(), " agents");
  if (agents.empty()) return;
  c10::InferenceMode guard;
  const int t = world.now().step;
  if (t < last_step_)
    IMAPSIM_FAIL("imap controller: act() at step ", t, " after step ", last_step_, "; call reset() first");
  if (t != last_step_) {  // a second act() at the same step returns the same actions
    if (config_.reanchor_steps > 0 && t - anchor_step_ >= config_.reanchor_steps) anchor(world, t);
    if (!slots_.empty()) {
      // Steps no act() was asked for (normally none) are still fed, teacher-forced, so the
      // recurrence never skips a step.
      for (int u = last_step_ + 1; u < t; ++u) feed(world, u);
      feed(world, t);
    }
    last_step_ = t;
  }
  for (std::size_t k = 0; k < agents.size(); ++k) {
    const int i = agents[k];
    const bool ours = i >= 0 && i < static_cast<int>(slot_of_.size()) && is_controlled_[i];
    const int slot = ours ? slot_of_[i] : -1;
    if (slot < 0) {
      const std::string id = i >= 0 && i < static_cast<int>(world.scenario.tracks.size())
                                 ? std::to_string(world.scenario.tracks[i].id)
                                 : "index " + std::to_string(i);
      IMAPSIM_FAIL("imap controller: agent ", id, " is not in the policy scene (not given at reset or not present at step ",
                   anchor_step_, ")");
    }
    const float* act = actions_.data_ptr<float>() + slot * learning::kActionDim;
    out[k] = Action{act[0], act[1]};
    const double v = world.now().agents[i].speed_mps;
    if (config_.standstill_accel_mps2 > 0.0 && v < ImapControllerConfig::kStandstillSpeedMps &&
        act[0] < config_.standstill_accel_mps2 && world.scenario.tracks[i].type == AgentType::kVehicle)
      out[k] = Action{-v / world.dynamics.dt_s, 0.0};
  }
}

}  // namespace imapsim::imap
