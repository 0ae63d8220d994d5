#include "planners/cem.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "env/core/error.h"

namespace imapsim::planners {
namespace {

// Reward of a known concave quadratic with its maximum at `target` [H, 2].
CemObjective quadratic(const torch::Tensor& target) {
  return [target](const torch::Tensor& s) { return -(s - target.unsqueeze(0)).pow(2).sum({1, 2}); };
}

CemConfig small_config() {
  CemConfig c;
  c.samples = 64;
  c.elites = 8;
  return c;
}

std::unique_ptr<Cem> run(const CemConfig& c, std::uint64_t seed, const torch::Tensor& target, int iterations) {
  auto cem = std::make_unique<Cem>(c, seed);
  cem->reset(torch::zeros_like(target));
  for (int i = 0; i < iterations; ++i) cem->step(quadratic(target));
  return cem;
}

TEST(Cem, FindsTheOptimumOfAQuadratic) {
  torch::set_num_threads(1);
  const auto target = torch::tensor({{2.0, 0.3}, {-1.0, -0.5}, {3.5, 0.0}, {0.5, 0.8}, {-4.0, -0.2}});
  const auto cem = run(small_config(), 1, target, 40);
  const auto mean = cem->mean();
  EXPECT_LT((mean - target).abs().max().item<double>(), 0.05) << mean;
  // The record has one entry per iteration and the best reward approaches the optimum (0).
  ASSERT_EQ(cem->record().iterations.size(), 40u);
  EXPECT_GT(cem->record().iterations.back().best_reward, -0.01);
  EXPECT_LT(cem->record().iterations.front().best_reward, cem->record().iterations.back().best_reward);
  EXPECT_GE(cem->best_reward(), cem->record().iterations.back().best_reward);
  EXPECT_LT((cem->best_sample() - target).abs().max().item<double>(), 0.1);
  // The std shrinks towards its floor.
  EXPECT_LT(cem->record().iterations.back().mean_std_accel, 0.2);
}

TEST(Cem, RespectsTheActionBounds) {
  torch::set_num_threads(1);
  CemConfig c = small_config();
  c.init_std_accel_mps2 = 4.0, c.init_std_yaw_rate_radps = 2.0;  // most raw samples fall outside
  // Optimum outside the bounds: alpha = 8 > 5, r = -3 < -1.
  const auto target = torch::tensor({{8.0, -3.0}, {8.0, -3.0}, {-9.0, 2.0}});
  Cem cem(c, 3);
  cem.reset(torch::tensor({{6.0, 0.0}, {0.0, 0.0}, {0.0, -7.0}}));  // warm start outside: clamped
  EXPECT_LE(cem.mean().abs().select(1, 0).max().item<double>(), 5.0);
  EXPECT_LE(cem.mean().abs().select(1, 1).max().item<double>(), 1.0);
  for (int i = 0; i < 30; ++i) {
    const auto s = cem.sample();
    ASSERT_LE(s.select(-1, 0).abs().max().item<double>(), 5.0);
    ASSERT_LE(s.select(-1, 1).abs().max().item<double>(), 1.0);
    cem.update(s, quadratic(target)(s));
  }
  const auto expect = torch::tensor({{5.0, -1.0}, {5.0, -1.0}, {-5.0, 1.0}});
  EXPECT_LT((cem.mean() - expect).abs().max().item<double>(), 0.05) << cem.mean();
  // Custom bounds are honoured too.
  c.dynamics.max_accel_mps2 = 2.0, c.dynamics.max_yaw_rate_radps = 0.25;
  Cem narrow(c, 3);
  narrow.reset(torch::zeros({3, 2}));
  const auto s = narrow.sample();
  EXPECT_LE(s.select(-1, 0).abs().max().item<double>(), 2.0);
  EXPECT_LE(s.select(-1, 1).abs().max().item<double>(), 0.25);
  EXPECT_EQ(s.select(-1, 0).abs().max().item<double>(), 2.0);  // std 4 -> some samples clamped
}

TEST(Cem, DeterministicForASeed) {
  torch::set_num_threads(1);
  const auto target = torch::tensor({{1.0, 0.1}, {2.0, -0.1}, {0.0, 0.4}});
  const auto a = run(small_config(), 42, target, 5)->mean(), b = run(small_config(), 42, target, 5)->mean();
  const auto c = run(small_config(), 43, target, 5)->mean();
  EXPECT_TRUE(torch::equal(a, b));
  EXPECT_FALSE(torch::equal(a, c));
}

TEST(Cem, UpdateTakesTheMeanAndStdOfTheElitesWithSmoothing) {
  CemConfig c;
  c.samples = 4, c.elites = 2;
  c.min_std_accel_mps2 = 0.0, c.min_std_yaw_rate_radps = 0.0;
  Cem cem(c, 0);
  cem.reset(torch::zeros({1, 2}, torch::kFloat64));
  const auto samples = torch::tensor({{{1.0, 0.1}}, {{3.0, 0.3}}, {{-2.0, 0.0}}, {{4.0, -0.5}}}, torch::kFloat64);
  // Rewards rank samples 1 and 3 first (NaN is never an elite).
  const auto rewards = torch::tensor({0.0, 5.0, std::numeric_limits<double>::quiet_NaN(), 2.0}, torch::kFloat64);
  const auto it = cem.update(samples, rewards);
  EXPECT_DOUBLE_EQ(it.best_reward, 5.0);
  EXPECT_DOUBLE_EQ(it.elite_mean_reward, 3.5);
  EXPECT_NEAR(cem.mean()[0][0].item<double>(), 3.5, 1e-12);
  EXPECT_NEAR(cem.mean()[0][1].item<double>(), -0.1, 1e-12);
  EXPECT_NEAR(cem.std()[0][0].item<double>(), 0.5, 1e-12);   // population std of {3, 4}
  EXPECT_NEAR(cem.std()[0][1].item<double>(), 0.4, 1e-12);   // of {0.3, -0.5}
  EXPECT_TRUE(torch::equal(cem.best_sample(), samples[1]));

  // Smoothing 0.5: halfway between the old mean/std and the elites'.
  c.mean_smoothing = 0.5, c.std_smoothing = 0.5;
  Cem smooth(c, 0);
  smooth.reset(torch::zeros({1, 2}, torch::kFloat64), torch::tensor({{1.0, 0.2}}, torch::kFloat64));
  smooth.update(samples, rewards);
  EXPECT_NEAR(smooth.mean()[0][0].item<double>(), 1.75, 1e-12);
  EXPECT_NEAR(smooth.std()[0][0].item<double>(), 0.75, 1e-12);
  EXPECT_NEAR(smooth.std()[0][1].item<double>(), 0.3, 1e-12);

  // The std floor.
  c.mean_smoothing = c.std_smoothing = 0.0;
  c.min_std_accel_mps2 = 0.9;
  Cem floor(c, 0);
  floor.reset(torch::zeros({1, 2}, torch::kFloat64));
  floor.update(samples, rewards);
  EXPECT_NEAR(floor.std()[0][0].item<double>(), 0.9, 1e-12);
}

TEST(Cem, WarmStartAndIncludeMean) {
  torch::set_num_threads(1);
  const auto target = torch::tensor({{1.0, 0.2}, {-1.0, 0.1}});
  CemConfig c = small_config();
  c.include_mean = true;
  Cem cem(c, 5);
  cem.reset(target);  // warm start at the optimum
  const auto s = cem.sample();
  EXPECT_TRUE(torch::equal(s[c.samples - 1], target));  // the mean is one of the samples
  cem.update(s, quadratic(target)(s));
  EXPECT_EQ(cem.best_reward(), 0.0);  // so the best sample is the warm start itself
  EXPECT_TRUE(torch::equal(cem.best_sample(), target));
}

TEST(Cem, RejectsBadShapes) {
  CemConfig c = small_config();
  c.elites = 100;
  EXPECT_THROW(Cem(c, 0), ContractError);
  Cem cem(small_config(), 0);
  EXPECT_THROW(cem.sample(), ContractError);
  EXPECT_THROW(cem.reset(torch::zeros({3, 3})), ContractError);
  cem.reset(torch::zeros({3, 2}));
  EXPECT_THROW(cem.update(torch::zeros({64, 4, 2}), torch::zeros({64})), ContractError);
  EXPECT_THROW(cem.update(torch::zeros({64, 3, 2}), torch::zeros({63})), ContractError);
}

TEST(Cem, IterationsToWithin) {
  const std::vector<double> s{-10.0, -5.0, -1.2, -1.005, -1.02, -1.001, -1.0};
  // Within 1% of -1 from index 5 on (-1.02 at index 4 is outside the band).
  EXPECT_EQ(iterations_to_within(s, 0.01), 6);
  EXPECT_EQ(iterations_to_within(s, 0.05), 4);
  EXPECT_EQ(iterations_to_within(s, 20.0), 1);
  EXPECT_EQ(iterations_to_within(std::vector<double>{}, 0.01), 0);
  EXPECT_EQ(iterations_to_within(std::vector<double>{3.0, 0.5, 0.0}, 0.01), 3);
}

}  // namespace
}  // namespace imapsim::planners
