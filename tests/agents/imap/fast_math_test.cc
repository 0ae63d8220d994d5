// The policy step's vector transcendentals (agents/imap/fast_math.h) on both paths against
// double-precision references: exp and tanh within 1.5 ulp, sigmoid within 3 (as ATen's),
// over the range the network feeds them (and the
// ends: denormal and zero results, overflow, the polynomial/exponential switch of tanh at 0.625),
// NaN kept, every tail length written exactly to its end.
#include "agents/imap/fast_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "agents/imap/avx512_switch.h"
#include "tests/agents/imap/kernel_path.h"

namespace imapsim::imap::fast {
namespace {


std::vector<float> arguments(float lo, float hi) {
  std::vector<float> x;
  for (int i = 0; i <= 200000; ++i) x.push_back(lo + (hi - lo) * static_cast<float>(i) / 200000.0f);
  for (float v : {0.0f, -0.0f, 1e-30f, -1e-30f, 1e-6f, -1e-6f, 0.6249999f, 0.625f, 0.6250001f, -0.625f, 9.0f, -9.0f,
                  8.999f, 40.0f, -40.0f})
    x.push_back(v);
  return x;
}

// Error in units of the float spacing at the reference (the denormal spacing below FLT_MIN).
double ulps(float got, double ref) {
  const double spacing =
      std::max(std::abs(static_cast<double>(std::nextafter(static_cast<float>(ref), std::numeric_limits<float>::infinity())) -
                        static_cast<double>(static_cast<float>(ref))),
               static_cast<double>(std::numeric_limits<float>::denorm_min()));
  return std::abs(static_cast<double>(got) - ref) / spacing;
}

template <class Fast, class Ref>
double max_ulps(Fast fast, Ref ref, const std::vector<float>& x) {
  auto y = x;
  fast(y.data(), static_cast<long>(y.size()));
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, ulps(y[i], ref(static_cast<double>(x[i]))));
  return worst;
}

double sigmoid_ref(double x) { return 1.0 / (1.0 + std::exp(-x)); }
double exp_ref(double x) { return std::exp(x); }
double tanh_ref(double x) { return std::tanh(x); }

void check_accuracy(bool avx512) {
  ScopedKernelPath path(avx512);
  const double e = max_ulps(exp_inplace, exp_ref, arguments(-103.0f, 88.7f));
  const double t = max_ulps(tanh_inplace, tanh_ref, arguments(-12.0f, 12.0f));
  const double s = max_ulps(sigmoid_inplace, sigmoid_ref, arguments(-30.0f, 30.0f));
  ::testing::Test::RecordProperty("exp_ulps", std::to_string(e));
  ::testing::Test::RecordProperty("tanh_ulps", std::to_string(t));
  ::testing::Test::RecordProperty("sigmoid_ulps", std::to_string(s));
  std::printf("max error: exp %.2f, tanh %.2f, sigmoid %.2f ulp (%s)\n", e, t, s, avx512 ? "AVX-512" : "ATen");
  EXPECT_LE(e, 1.5);
  EXPECT_LE(t, 1.5);
  EXPECT_LE(s, 3.0);  // 1 / (1 + e^-x) rounds three times: ATen's own is 2.35 ulp here
}

void check_ends_and_tails(bool avx512) {
  ScopedKernelPath path(avx512);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> x{nan, 200.0f, -200.0f, inf, -inf};
  auto ex = x, th = x, sg = x;
  exp_inplace(ex.data(), 5), tanh_inplace(th.data(), 5), sigmoid_inplace(sg.data(), 5);
  EXPECT_TRUE(std::isnan(ex[0]) && std::isnan(th[0]) && std::isnan(sg[0]));
  EXPECT_EQ(std::vector<float>(ex.begin() + 1, ex.end()), (std::vector<float>{inf, 0.0f, inf, 0.0f}));
  EXPECT_EQ(std::vector<float>(th.begin() + 1, th.end()), (std::vector<float>{1.0f, -1.0f, 1.0f, -1.0f}));
  EXPECT_EQ(std::vector<float>(sg.begin() + 1, sg.end()), (std::vector<float>{1.0f, 0.0f, 1.0f, 0.0f}));
  for (long n = 0; n <= 33; ++n) {
    std::vector<float> v(40, 7.0f);
    tanh_inplace(v.data(), n);
    for (long i = 0; i < 40; ++i) ASSERT_EQ(v[i], i < n ? std::tanh(7.0f) : 7.0f) << "n " << n << " element " << i;
  }
}

TEST(FastMath, AtenPathIsAccurateAndKeepsTheEnds) {
  check_accuracy(false);
  check_ends_and_tails(false);
}

TEST(FastMath, Avx512PathIsAccurateAndKeepsTheEndsWhereTheCpuHasIt) {
  if (!avx512_path_runs_here()) GTEST_SKIP() << "this CPU has no AVX-512F: the kernels cannot run here (the ATen path is tested above)";
  ScopedKernelPath path(true);
  ASSERT_TRUE(avx512_kernels_enabled());
  check_accuracy(true);
  check_ends_and_tails(true);
}

}  // namespace
}  // namespace imapsim::imap::fast
