#pragma once
// Cross-entropy method over ego action sequences (paper section 4 and appendix D, Algorithms 1
// and 2): sample M sequences [M, H, 2] from a Gaussian around the mean with a per-step,
// per-channel std, keep the k best (elites), move the mean (and the std) to the elites.
//
// The optimiser is a stepper, not a loop: ILF-MPC calls step() with an objective that rolls the
// policy out for all M samples, IBR-MPC calls it against trajectories it fixed beforehand. Both
// maximise a reward. Samples are clamped to the unicycle's action bounds before they are scored,
// so the elites, and hence the mean, always lie inside the bounds.
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <torch/torch.h>

#include "env/dynamics.h"

namespace imapsim::planners {

struct CemConfig {
  int samples = 128;  // M (paper: 128)
  // k. The paper does not give it; 1/8 of M is a common choice (and matches M = 128 -> 16).
  int elites = 16;
  // Std of every step at the start of a plan (reset()), per action channel.
  double init_std_accel_mps2 = 1.5;
  double init_std_yaw_rate_radps = 0.3;
  // Lower bound of the std after an update, so that the search never collapses to a point
  // before the iterations end (also keeps a receding-horizon warm start explorable).
  double min_std_accel_mps2 = 0.05;
  double min_std_yaw_rate_radps = 0.01;
  // new = (1 - smoothing) * elite statistic + smoothing * old. 0 is the paper's plain
  // "mean of the elites"; values near 1 slow the search down.
  double mean_smoothing = 0.0;
  double std_smoothing = 0.0;
  // Replace the last sample with the current mean (not in the paper): the mean is then always
  // scored, so the best sample is never worse than the warm start.
  bool include_mean = false;
  // Action bounds (alpha, r) and dt of the unicycle the ego drives.
  DynamicsConfig dynamics;
};

// One CEM iteration, as recorded for convergence plots.
struct CemIteration {
  double best_reward = 0.0;        // best sample of this iteration
  double elite_mean_reward = 0.0;  // mean reward of this iteration's elites
  double mean_std_accel = 0.0;     // std after the update, averaged over the horizon
  double mean_std_yaw_rate = 0.0;
};

struct CemRecord {
  std::vector<CemIteration> iterations;
  std::vector<double> best_rewards() const;
  std::vector<double> elite_mean_rewards() const;
};

// Number of iterations after which `series` stays within `fraction` (0.01 = 1%) of its last
// value: the smallest n such that |series[i] - last| <= fraction * |last| for every i >= n - 1.
// 0 for an empty series; `last` equal to 0 is compared with an absolute tolerance of `fraction`.
int iterations_to_within(std::span<const double> series, double fraction);

// The objective: samples [M, H, 2] -> rewards [M] (higher is better).
using CemObjective = std::function<torch::Tensor(const torch::Tensor& samples)>;

class Cem {
 public:
  // `seed` seeds the optimiser's own torch generator: the same seed, config, objective and
  // torch thread count give the same samples, bit for bit.
  Cem(const CemConfig& config, std::uint64_t seed);

  const CemConfig& config() const { return config_; }

  // Starts a search from `mean` [H, 2] (the warm start; clamped into the bounds), with the
  // configured initial std, or with `std` [H, 2] when given. Clears the record and the best
  // sample.
  void reset(const torch::Tensor& mean, const torch::Tensor& std = {});
  // Sets the std back to the configured initial std, keeping mean, record and best sample.
  void reset_std();

  // M samples [M, H, 2] around the mean, clamped to the bounds (dtype of the mean).
  torch::Tensor sample();
  // Scores given samples: picks the elites, updates mean and std, appends to the record and
  // keeps the best sample seen since reset(). rewards [M]; NaN counts as -infinity.
  CemIteration update(const torch::Tensor& samples, const torch::Tensor& rewards);
  // sample() + objective + update().
  CemIteration step(const CemObjective& objective);

  const torch::Tensor& mean() const { return mean_; }  // [H, 2]
  const torch::Tensor& std() const { return std_; }    // [H, 2]
  const CemRecord& record() const { return record_; }
  const torch::Tensor& best_sample() const { return best_sample_; }  // [H, 2]; undefined before update()
  double best_reward() const { return best_reward_; }
  // The samples of the last update() [M, H, 2] (for drawing the search); undefined before.
  const torch::Tensor& last_samples() const { return last_samples_; }

  // Clamps action sequences [..., 2] into the bounds of `dynamics`.
  static torch::Tensor clamp_to_bounds(const torch::Tensor& actions, const DynamicsConfig& dynamics);

 private:
  CemConfig config_;
  torch::Generator generator_;
  torch::Tensor mean_, std_, min_std_;
  CemRecord record_;
  torch::Tensor best_sample_;
  double best_reward_ = 0.0;
  torch::Tensor last_samples_;
};

}  // namespace imapsim::planners
