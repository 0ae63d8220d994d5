#include "python/src/batched_envs.h"

#include <algorithm>
#include <iterator>
#include <cmath>
#include <map>

#include "env/core/error.h"
#include "env/io/scenario_loader.h"

namespace imapsim::python {

BatchedEnvs::BatchedEnvs(const std::vector<EnvConfig>& configs, const ControlSpec& control, int threads) {
  if (configs.empty()) IMAPSIM_FAIL("VectorEnv: num_envs must be at least 1");
  if (threads < 1) IMAPSIM_FAIL("VectorEnv: threads must be at least 1, got ", threads);
  // A file is parsed once per distinct scene, and compiled (SceneModel: re-centred scene, road
  // geometry, road index, paths) once per distinct config: envs of equal configs share the model.
  std::map<std::string, Scenario> scenes;
  std::vector<std::pair<EnvConfig, DrivenModel>> models;
  for (const EnvConfig& c : configs) {
    auto model = std::find_if(models.begin(), models.end(), [&](const auto& m) { return m.first == c; });
    if (model == models.end()) {
      auto it = scenes.find(c.scene);
      if (it == scenes.end()) it = scenes.emplace(c.scene, load_scenario(c.scene)).first;
      models.emplace_back(c, driven_model(c, &it->second, control));
      model = std::prev(models.end());
    }
    envs_.push_back(std::make_unique<DrivenEnv>(model->second, std::nullopt));
    max_agents_ = std::max(max_agents_, static_cast<int>(envs_.back()->possible_agents().size()));
    const int d = envs_.back()->obs_dim();
    if (obs_dim_ != 0 && d != obs_dim_)
      IMAPSIM_FAIL("VectorEnv: every env needs the same observation size (", obs_dim_, " vs ", d, " for ", c.name, ")");
    obs_dim_ = d;
  }
  num_scene_models_ = static_cast<int>(models.size());
  const std::size_t n = envs_.size(), slots = n * std::max(max_agents_, 1);
  obs_.assign(slots * obs_dim_, 0.0f);
  rewards_.assign(slots, 0.0f);
  alive_.assign(slots, 0);
  terminated_.assign(slots, 0);
  truncated_.assign(slots, 0);
  ids_.assign(slots, -1);
  episode_done_.assign(n, 0);
  episode_return_.assign(n, 0.0);
  running_return_.assign(n, 0.0);
  episode_length_.assign(n, 0);
  errors_.assign(n, nullptr);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& ids = envs_[i]->possible_agents();
    std::copy(ids.begin(), ids.end(), ids_.begin() + i * max_agents_);
  }
  threads = std::min<int>(threads, static_cast<int>(n));
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { worker(t); });
}

BatchedEnvs::~BatchedEnvs() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (auto& w : workers_) w.join();
}

void BatchedEnvs::worker(int t) {
  std::uint64_t seen = 0;
  for (;;) {
    void (BatchedEnvs::*job)(int) = nullptr;
    {
      std::unique_lock lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    for (int i = t; i < num_envs(); i += threads()) (this->*job)(i);
    {
      std::lock_guard lock(mutex_);
      if (--pending_ == 0) finished_.notify_one();
    }
  }
}

void BatchedEnvs::run_parallel(void (BatchedEnvs::*job)(int)) {
  std::fill(errors_.begin(), errors_.end(), nullptr);
  {
    std::lock_guard lock(mutex_);
    job_ = job;
    pending_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  start_.notify_all();
  for (int i = 0; i < num_envs(); i += threads()) (this->*job)(i);
  {
    std::unique_lock lock(mutex_);
    finished_.wait(lock, [&] { return pending_ == 0; });
  }
  for (const auto& e : errors_)
    if (e) std::rethrow_exception(e);
}

void BatchedEnvs::write_reset(int i, const ResetResult& r) {
  const std::size_t base = static_cast<std::size_t>(i) * max_agents_;
  std::fill(obs_.begin() + base * obs_dim_, obs_.begin() + (base + max_agents_) * obs_dim_, 0.0f);
  std::fill(alive_.begin() + base, alive_.begin() + base + max_agents_, 0);
  const auto& ids = envs_[i]->possible_agents();
  for (std::size_t k = 0; k < ids.size(); ++k) {
    auto it = r.observations.find(ids[k]);
    if (it == r.observations.end()) continue;
    std::copy(it->second.begin(), it->second.end(), obs_.begin() + (base + k) * obs_dim_);
    alive_[base + k] = 1;
  }
  running_return_[i] = 0.0;
}

void BatchedEnvs::reset_job(int i) {
  try {
    write_reset(i, envs_[i]->reset(reset_seeds_[i]));
    const std::size_t base = static_cast<std::size_t>(i) * max_agents_;
    std::fill(rewards_.begin() + base, rewards_.begin() + base + max_agents_, 0.0f);
    std::fill(terminated_.begin() + base, terminated_.begin() + base + max_agents_, 0);
    std::fill(truncated_.begin() + base, truncated_.begin() + base + max_agents_, 0);
    episode_done_[i] = 0;
    episode_return_[i] = 0.0;
    episode_length_[i] = 0;
  } catch (...) {
    errors_[i] = std::current_exception();
  }
}

void BatchedEnvs::reset(const std::vector<std::uint64_t>& seeds) {
  if (static_cast<int>(seeds.size()) != num_envs())
    IMAPSIM_FAIL("VectorEnv.reset: ", seeds.size(), " seeds for ", num_envs(), " envs");
  reset_seeds_ = seeds;
  run_parallel(&BatchedEnvs::reset_job);
}

void BatchedEnvs::step_one(int i, const float* actions) {
  try {
    DrivenEnv& env = *envs_[i];
    const std::size_t base = static_cast<std::size_t>(i) * max_agents_;
    const auto& ids = env.possible_agents();
    AgentMap<Action> act;
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (!alive_[base + k]) continue;
      const float* a = actions + (base + k) * 2;
      if (!std::isfinite(a[0]) || !std::isfinite(a[1]))
        IMAPSIM_FAIL("VectorEnv: env ", i, " agent ", ids[k], " (slot ", k, ") has a non-finite action (", a[0], ", ", a[1], ")");
      act[ids[k]] = Action{a[0], a[1]};
    }
    const StepResult& r = env.step(act);
    std::fill(rewards_.begin() + base, rewards_.begin() + base + max_agents_, 0.0f);
    std::fill(terminated_.begin() + base, terminated_.begin() + base + max_agents_, 0);
    std::fill(truncated_.begin() + base, truncated_.begin() + base + max_agents_, 0);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const std::size_t s = base + k;
      if (!alive_[s]) continue;
      const double reward = r.rewards.at(ids[k]);
      rewards_[s] = static_cast<float>(reward);
      running_return_[i] += reward;
      terminated_[s] = r.terminated.at(ids[k]);
      truncated_[s] = r.truncated.at(ids[k]);
      auto it = r.observations.find(ids[k]);
      if (it != r.observations.end())
        std::copy(it->second.begin(), it->second.end(), obs_.begin() + s * obs_dim_);
      if (terminated_[s] || truncated_[s]) alive_[s] = 0;
    }
    ++episode_length_[i];
    episode_done_[i] = 0;
    bool any_alive = false;
    for (std::size_t k = 0; k < ids.size(); ++k) any_alive |= alive_[base + k] != 0;
    if (env.done() || !any_alive) {
      episode_done_[i] = 1;
      episode_return_[i] = running_return_[i];
      const int length = episode_length_[i];
      write_reset(i, env.reset(std::nullopt));
      episode_length_[i] = length;
    }
  } catch (...) {
    errors_[i] = std::current_exception();
  }
}

void BatchedEnvs::step(const float* actions) {
  // episode_length counts the current episode; the finished one's length is reported once.
  for (int i = 0; i < num_envs(); ++i)
    if (episode_done_[i]) episode_length_[i] = 0;
  step_actions_ = actions;
  run_parallel(&BatchedEnvs::step_job);
}

}  // namespace imapsim::python
