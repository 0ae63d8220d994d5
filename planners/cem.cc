#include "planners/cem.h"

#include <cmath>
#include <limits>

#include "env/core/error.h"

namespace imapsim::planners {

std::vector<double> CemRecord::best_rewards() const {
  std::vector<double> out;
  out.reserve(iterations.size());
  for (const auto& it : iterations) out.push_back(it.best_reward);
  return out;
}

std::vector<double> CemRecord::elite_mean_rewards() const {
  std::vector<double> out;
  out.reserve(iterations.size());
  for (const auto& it : iterations) out.push_back(it.elite_mean_reward);
  return out;
}

int iterations_to_within(std::span<const double> series, double fraction) {
  if (series.empty()) return 0;
  const double last = series.back();
  const double tol = last == 0.0 ? fraction : fraction * std::abs(last);
  // Walk back from the end while the series is inside the band; the answer is one past the
  // last iteration outside it.
  std::size_t n = series.size();
  while (n > 0 && std::abs(series[n - 1] - last) <= tol) --n;
  return static_cast<int>(n) + 1;
}

Cem::Cem(const CemConfig& config, std::uint64_t seed)
    : config_(config), generator_(at::detail::createCPUGenerator(seed)) {
  IMAPSIM_CHECK(config.samples >= 1, "CEM samples ", config.samples);
  IMAPSIM_CHECK(config.elites >= 1 && config.elites <= config.samples, "CEM elites ", config.elites,
                " with ", config.samples, " samples");
  IMAPSIM_CHECK(config.mean_smoothing >= 0.0 && config.mean_smoothing <= 1.0 &&
                    config.std_smoothing >= 0.0 && config.std_smoothing <= 1.0,
                "CEM smoothing must lie in [0, 1]");
  IMAPSIM_CHECK(config.init_std_accel_mps2 >= 0.0 && config.init_std_yaw_rate_radps >= 0.0 &&
                    config.min_std_accel_mps2 >= 0.0 && config.min_std_yaw_rate_radps >= 0.0,
                "CEM std must be >= 0");
}

torch::Tensor Cem::clamp_to_bounds(const torch::Tensor& actions, const DynamicsConfig& d) {
  IMAPSIM_CHECK(actions.size(-1) == 2, "action sequences must end in 2 channels, got ", actions.sizes());
  const auto hi = torch::tensor({d.max_accel_mps2, d.max_yaw_rate_radps}, actions.options());
  return torch::max(torch::min(actions, hi), -hi);
}

void Cem::reset(const torch::Tensor& mean, const torch::Tensor& std) {
  IMAPSIM_CHECK(mean.dim() == 2 && mean.size(1) == 2 && mean.size(0) >= 1, "CEM mean must be [H, 2], got ",
                mean.sizes());
  mean_ = clamp_to_bounds(mean.detach(), config_.dynamics).clone();
  const auto opts = mean_.options();
  if (std.defined()) {
    IMAPSIM_CHECK(std.sizes() == mean.sizes(), "CEM std ", std.sizes(), " vs mean ", mean.sizes());
    std_ = std.detach().to(opts).clone();
  } else {
    reset_std();
  }
  min_std_ = torch::tensor({config_.min_std_accel_mps2, config_.min_std_yaw_rate_radps}, opts);
  record_ = {};
  best_sample_ = torch::Tensor();
  best_reward_ = -std::numeric_limits<double>::infinity();
}

void Cem::reset_std() {
  IMAPSIM_CHECK(mean_.defined(), "Cem::reset_std before reset");
  std_ = torch::tensor({config_.init_std_accel_mps2, config_.init_std_yaw_rate_radps}, mean_.options())
             .expand_as(mean_)
             .clone();
}

torch::Tensor Cem::sample() {
  IMAPSIM_CHECK(mean_.defined(), "Cem::sample before reset");
  const long m = config_.samples, h = mean_.size(0);
  auto eps = at::randn({m, h, 2}, generator_, mean_.options());
  auto s = clamp_to_bounds(mean_.unsqueeze(0) + std_.unsqueeze(0) * eps, config_.dynamics);
  if (config_.include_mean) s[m - 1].copy_(mean_);
  return s;
}

CemIteration Cem::update(const torch::Tensor& samples, const torch::Tensor& rewards) {
  IMAPSIM_CHECK(mean_.defined(), "Cem::update before reset");
  IMAPSIM_CHECK(samples.dim() == 3 && samples.size(1) == mean_.size(0) && samples.size(2) == 2,
                "CEM samples must be [M, ", mean_.size(0), ", 2], got ", samples.sizes());
  IMAPSIM_CHECK(rewards.dim() == 1 && rewards.size(0) == samples.size(0), "CEM rewards must be [",
                samples.size(0), "], got ", rewards.sizes());
  last_samples_ = samples.detach();
  const long k = std::min<long>(config_.elites, samples.size(0));
  // NaN would sort arbitrarily; a candidate whose reward is undefined is never an elite.
  auto r = torch::nan_to_num(rewards.detach().to(torch::kFloat64), -std::numeric_limits<double>::infinity());
  auto [top, idx] = torch::topk(r, k, /*dim=*/0, /*largest=*/true, /*sorted=*/true);
  auto elites = samples.detach().index_select(0, idx).to(mean_.scalar_type());
  const double sm = config_.mean_smoothing, ss = config_.std_smoothing;
  const auto elite_mean = elites.mean(0);
  // Population std of the elites (the maximum-likelihood Gaussian fit CEM calls for).
  const auto elite_std = (elites - elite_mean).pow(2).mean(0).sqrt();
  // Clamped so that the mean stays inside the bounds even for samples not drawn by sample().
  mean_ = clamp_to_bounds((1.0 - sm) * elite_mean + sm * mean_, config_.dynamics);
  std_ = torch::max((1.0 - ss) * elite_std + ss * std_, min_std_.expand_as(std_));

  CemIteration it;
  it.best_reward = top[0].item<double>();
  it.elite_mean_reward = top.mean().item<double>();
  it.mean_std_accel = std_.select(1, 0).mean().item<double>();
  it.mean_std_yaw_rate = std_.select(1, 1).mean().item<double>();
  if (!best_sample_.defined() || it.best_reward > best_reward_) {
    best_reward_ = it.best_reward;
    best_sample_ = elites[0].clone();
  }
  record_.iterations.push_back(it);
  return it;
}

CemIteration Cem::step(const CemObjective& objective) {
  auto s = sample();
  return update(s, objective(s));
}

}  // namespace imapsim::planners
