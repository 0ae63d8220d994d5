#include "apps/eval/sim_agents_score.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "env/core/error.h"

namespace imapsim::apps::eval::sim_agents {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Bernoulli features are a two-bin histogram over [-0.5, 1.5], as WOSAC builds them.
constexpr FeatureConfig bernoulli_bins(const FeatureConfig& c) {
  FeatureConfig b = c;
  b.min_val = -0.5, b.max_val = 1.5, b.num_bins = 2;
  return b;
}

}  // namespace

int histogram_bin(const FeatureConfig& c, double v) {
  if (std::isnan(v)) return -1;
  v = std::clamp(v, c.min_val, c.max_val);
  const int bin = static_cast<int>(std::floor((v - c.min_val) / (c.max_val - c.min_val) * c.num_bins));
  return std::clamp(bin, 0, c.num_bins - 1);  // the last bin holds max_val
}

void BinCounts::add(const FeatureConfig& c, double v, double weight) {
  const int bin = histogram_bin(c, v);
  if (bin < 0) return;
  count[bin] += weight;
  total += weight;
}

double BinCounts::log_prob(const FeatureConfig& c, double v) const {
  const int bin = histogram_bin(c, v);
  IMAPSIM_CHECK(bin >= 0);
  return std::log((count[bin] + c.pseudocount) / (total + c.num_bins * c.pseudocount));
}

double metametric(const std::array<double, kNumFeatures>& likelihood) {
  double m = 0.0;
  for (int f = 0; f < kNumFeatures; ++f) m += kWosac2025[f].weight * likelihood[f];
  return m;
}

std::array<double, kNumBuckets> buckets(const std::array<double, kNumFeatures>& likelihood) {
  std::array<double, kNumBuckets> sum{}, weight{};
  for (int f = 0; f < kNumFeatures; ++f) {
    const int b = static_cast<int>(kWosac2025[f].bucket);
    sum[b] += kWosac2025[f].weight * likelihood[f];
    weight[b] += kWosac2025[f].weight;
  }
  for (int b = 0; b < kNumBuckets; ++b) sum[b] /= weight[b];
  return sum;
}

SceneScore score_scene(const RolloutFeatures& log, std::span<const RolloutFeatures> rollouts,
                       std::span<const int> copies) {
  if (rollouts.empty()) IMAPSIM_FAIL("sim-agents score: no rollouts");
  if (copies.size() != rollouts.size()) IMAPSIM_FAIL("sim-agents score: ", copies.size(), " copy counts for ", rollouts.size(), " rollouts");
  for (const auto& r : rollouts)
    if (r.num_objects != log.num_objects || r.num_steps != log.num_steps)
      IMAPSIM_FAIL("sim-agents score: a rollout has ", r.num_objects, " objects x ", r.num_steps, " steps, the log ",
                   log.num_objects, " x ", log.num_steps);
  const int E = log.num_objects, S = log.num_steps;
  SceneScore score;
  score.objects = E;

  // Which logged (object, step) values are scored: the log's validity, and for differences the
  // validity of both neighbours (once for speeds, twice for accelerations), as WOSAC masks them.
  std::vector<std::uint8_t> speed_ok(log.valid.size(), 0), accel_ok(log.valid.size(), 0);
  for (int e = 0; e < E; ++e)
    for (int s = 1; s + 1 < S; ++s) speed_ok[log.at(e, s)] = log.valid[log.at(e, s - 1)] && log.valid[log.at(e, s + 1)];
  for (int e = 0; e < E; ++e)
    for (int s = 1; s + 1 < S; ++s) accel_ok[log.at(e, s)] = speed_ok[log.at(e, s - 1)] && speed_ok[log.at(e, s + 1)];

  double total_copies = 0.0;
  for (int c : copies) total_copies += c;
  for (int f = 0; f < kNumFeatures; ++f) {
    const FeatureConfig& config = kWosac2025[f];
    const Feature feature = static_cast<Feature>(f);
    double sum = 0.0;
    long scored = 0;
    if (config.bernoulli) {
      const FeatureConfig bins = bernoulli_bins(config);
      auto happened = [&](const RolloutFeatures& r, int e) {
        for (int s = 0; s < S; ++s)
          if (log.valid[log.at(e, s)] && r.value[f][r.at(e, s)] > 0.5) return 1.0;
        return 0.0;
      };
      for (int e = 0; e < E; ++e) {
        BinCounts counts(bins);
        for (std::size_t r = 0; r < rollouts.size(); ++r) counts.add(bins, happened(rollouts[r], e), copies[r]);
        sum += counts.log_prob(bins, happened(log, e));
        ++scored;
      }
    } else {
      const std::vector<std::uint8_t>& mask =
          feature == Feature::kLinearSpeed || feature == Feature::kAngularSpeed                 ? speed_ok
          : feature == Feature::kLinearAcceleration || feature == Feature::kAngularAcceleration ? accel_ok
                                                                                                : log.valid;
      for (int e = 0; e < E; ++e) {
        BinCounts counts(config);
        for (std::size_t r = 0; r < rollouts.size(); ++r)
          for (int s = 0; s < S; ++s) counts.add(config, rollouts[r].value[f][rollouts[r].at(e, s)], copies[r]);
        if (counts.total == 0) continue;  // no defined sample: nothing to compare against
        for (int s = 0; s < S; ++s) {
          const double v = log.value[f][log.at(e, s)];
          if (!mask[log.at(e, s)] || std::isnan(v)) continue;
          sum += counts.log_prob(config, v);
          ++scored;
        }
      }
    }
    score.likelihood[f] = scored > 0 ? std::exp(sum / scored) : kNaN;
  }
  score.metametric = metametric(score.likelihood);
  score.bucket = buckets(score.likelihood);

  // Displacement (not in the meta-metric, as in WOSAC): mean over rollouts and objects, and the
  // best rollout's mean over objects.
  double ade_sum = 0.0, ade_weight = 0.0, min_ade = std::numeric_limits<double>::infinity();
  for (std::size_t r = 0; r < rollouts.size(); ++r) {
    double mean = 0.0;
    int n = 0;
    for (double a : rollouts[r].ade_m)
      if (std::isfinite(a)) mean += a, ++n;
    if (n == 0) continue;
    mean /= n;
    ade_sum += copies[r] * mean, ade_weight += copies[r];
    min_ade = std::min(min_ade, mean);
  }
  score.ade_m = ade_weight > 0 ? ade_sum / ade_weight : kNaN;
  score.min_ade_m = ade_weight > 0 ? min_ade : kNaN;

  auto rate = [&](Feature f) {
    double events = 0.0;
    for (std::size_t r = 0; r < rollouts.size(); ++r)
      for (int e = 0; e < E; ++e) {
        bool any = false;
        for (int s = 0; s < S && !any; ++s)
          any = log.valid[log.at(e, s)] && rollouts[r].value[static_cast<int>(f)][rollouts[r].at(e, s)] > 0.5;
        events += any ? copies[r] : 0;
      }
    return E > 0 ? events / (total_copies * E) : kNaN;
  };
  score.collision_rate = rate(Feature::kCollision);
  score.offroad_rate = rate(Feature::kOffroad);
  score.red_light_rate = rate(Feature::kTrafficLightViolation);
  return score;
}

}  // namespace imapsim::apps::eval::sim_agents
