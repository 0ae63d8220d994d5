#pragma once
// WOSAC's estimators and scene score (estimators.py, metrics.py): how likely the logged features
// are under the distribution of the simulated ones.
//   histogram  per object, one histogram of the feature over every rollout and simulated step
//              (independent_timesteps), range-clipped, plus a pseudocount per bin; each logged
//              value scores the log-probability of its bin
//   Bernoulli  per object, "the event happened at some log-valid step" in each rollout against
//              the log's own indication, the same way with two bins
// A feature's likelihood is exp(mean log-probability over the scored (object, step) pairs, or
// objects for the Bernoulli ones); the meta-metric is the weighted sum of the likelihoods.
#include <array>
#include <span>
#include <string>
#include <vector>

#include "apps/eval/sim_agents_config.h"
#include "apps/eval/sim_agents_features.h"

namespace imapsim::apps::eval::sim_agents {

// Histogram bin of v under `config` (v clipped into [min_val, max_val]; NaN: -1).
int histogram_bin(const FeatureConfig& config, double v);

// Weighted sample counts per bin, for estimating one object's distribution.
struct BinCounts {
  std::vector<double> count;
  double total = 0.0;
  explicit BinCounts(const FeatureConfig& config) : count(config.num_bins, 0.0) {}
  // Adds `weight` copies of v (NaN samples are skipped: they mark an undefined difference).
  void add(const FeatureConfig& config, double v, double weight = 1.0);
  // log((count[bin(v)] + pseudocount) / (total + bins * pseudocount)).
  double log_prob(const FeatureConfig& config, double v) const;
};

struct SceneScore {
  std::string scene;
  int objects = 0;  // evaluated objects
  std::array<double, kNumFeatures> likelihood{};
  double metametric = 0.0;
  std::array<double, kNumBuckets> bucket{};
  double ade_m = 0.0, min_ade_m = 0.0;
  // Shares of (rollout, object) pairs with the event at some log-valid step.
  double collision_rate = 0.0, offroad_rate = 0.0, red_light_rate = 0.0;
};

// Scores the rollouts of one scene against its log. `copies[r]`: how many of the N rollouts
// rollout r stands for (a deterministic controller is run once and counted N times, which gives
// the same histograms as N identical runs). Throws Error when the objects do not line up.
SceneScore score_scene(const RolloutFeatures& log, std::span<const RolloutFeatures> rollouts,
                       std::span<const int> copies);

// Meta-metric and buckets from likelihoods (WOSAC's weights; a bucket is its weighted mean).
double metametric(const std::array<double, kNumFeatures>& likelihood);
std::array<double, kNumBuckets> buckets(const std::array<double, kNumFeatures>& likelihood);

}  // namespace imapsim::apps::eval::sim_agents
