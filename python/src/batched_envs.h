#pragma once
// N environments stepped together in C++ on a fixed pool of threads, with flat arrays that the
// Python VectorEnv shares without copies (numpy views of these buffers).
//
// Slots: env i's agent slot k is its k-th controlled agent at the start step (ascending id);
// max_agents is the largest such count over the envs, unused slots stay dead. Every step writes
// observations [N, A, D], alive [N, A] (the agent is live and takes the next action), rewards,
// terminated and truncated [N, A] (of the step just taken). An env whose episode ended is reset
// in the same call (auto-reset): its observations and alive mask are those of the new episode,
// episode_done[i] = 1, and episode_return[i] / episode_length[i] hold the finished episode's
// summed reward over its controlled agents and its step count.
//
// Seeds: reset(seeds) starts env i's seed sequence at seeds[i]; each auto-reset of env i draws
// the next episode seed from that sequence (DrivenEnv::reset without a seed). The same seed, configs
// and thread count give the same arrays bit for bit; envs never share state, so the result does
// not depend on the thread count either.
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "python/src/driven_env.h"

namespace imapsim::python {

class BatchedEnvs {
 public:
  // One config per env (the scene of equal configs is loaded once and shared).
  BatchedEnvs(const std::vector<EnvConfig>& configs, const ControlSpec& control, int threads);
  ~BatchedEnvs();
  BatchedEnvs(const BatchedEnvs&) = delete;
  BatchedEnvs& operator=(const BatchedEnvs&) = delete;

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int max_agents() const { return max_agents_; }
  // Distinct compiled scenes (SceneModel) behind the envs: envs of equal configs share one.
  int num_scene_models() const { return num_scene_models_; }
  int obs_dim() const { return obs_dim_; }
  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Env i's seed sequence starts at seeds[i] (seeds.size() == num_envs).
  void reset(const std::vector<std::uint64_t>& seeds);
  // actions: [N, max_agents, 2] (acceleration, yaw rate), read for alive slots only. Error
  // naming the env and agent for a non-finite action.
  void step(const float* actions);

  float* observations() { return obs_.data(); }
  std::uint8_t* alive() { return alive_.data(); }
  float* rewards() { return rewards_.data(); }
  std::uint8_t* terminated() { return terminated_.data(); }
  std::uint8_t* truncated() { return truncated_.data(); }
  std::uint8_t* episode_done() { return episode_done_.data(); }
  double* episode_return() { return episode_return_.data(); }
  std::int32_t* episode_length() { return episode_length_.data(); }
  std::int64_t* agent_ids() { return ids_.data(); }  // [N, A], -1 for unused slots
  DrivenEnv& env(int i) { return *envs_[i]; }

 private:
  void write_reset(int i, const ResetResult& r);
  void step_one(int i, const float* actions);
  void run_parallel(void (BatchedEnvs::*job)(int));
  void worker(int t);

  std::vector<std::unique_ptr<DrivenEnv>> envs_;
  int max_agents_ = 0, obs_dim_ = 0, num_scene_models_ = 0;
  std::vector<float> obs_, rewards_;
  std::vector<std::uint8_t> alive_, terminated_, truncated_, episode_done_;
  std::vector<double> episode_return_, running_return_;
  std::vector<std::int32_t> episode_length_;
  std::vector<std::int64_t> ids_;
  std::vector<std::exception_ptr> errors_;

  // The pool: thread t (0 = the caller) runs envs t, t + T, ... of each job.
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, finished_;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  void (BatchedEnvs::*job_)(int) = nullptr;
  const float* step_actions_ = nullptr;
  std::vector<std::uint64_t> reset_seeds_;
  void reset_job(int i);
  void step_job(int i) { step_one(i, step_actions_); }
};

}  // namespace imapsim::python
