#include "planners/tensor_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "env/core/error.h"

namespace imapsim::planners {
namespace {

TEST(TensorGeometry, CircleCoverContainsTheBox) {
  // A rotated 4.5 x 2 m box: every point of it lies in some cover circle, and the circles stay
  // within r - W/2 of the box's long sides.
  const double h = 0.7, L = 4.5, W = 2.0;
  const auto state = torch::tensor({3.0, -1.0, std::cos(h), std::sin(h), 0.0}, torch::kFloat64);
  const auto size = torch::tensor({L, W}, torch::kFloat64);
  const auto c = cover_centres(state, size);  // [3, 2]
  const double r = cover_radius(size).item<double>();
  EXPECT_DOUBLE_EQ(r, std::sqrt(std::pow(L / 6.0, 2) + 1.0));
  ASSERT_EQ(c.sizes(), (std::vector<long>{kCoverCircles, 2}));
  EXPECT_NEAR(c[1][0].item<double>(), 3.0, 1e-12);  // middle circle at the centre
  EXPECT_NEAR(c[2][0].item<double>(), 3.0 + L / 3.0 * std::cos(h), 1e-12);
  for (double u = -L / 2; u <= L / 2 + 1e-9; u += L / 20) {
    for (double v = -W / 2; v <= W / 2 + 1e-9; v += W / 10) {
      const double x = 3.0 + u * std::cos(h) - v * std::sin(h), y = -1.0 + u * std::sin(h) + v * std::cos(h);
      double best = 1e9;
      for (int j = 0; j < kCoverCircles; ++j)
        best = std::min(best, std::hypot(x - c[j][0].item<double>(), y - c[j][1].item<double>()));
      EXPECT_LE(best, r + 1e-9) << u << " " << v;
    }
  }
}

TEST(TensorGeometry, CoverOverlap) {
  const auto size = torch::tensor({4.0, 2.0}, torch::kFloat64);
  const double r = cover_radius(size).item<double>();
  const auto ego = cover_centres(torch::tensor({0.0, 0.0, 1.0, 0.0, 0.0}, torch::kFloat64), size);
  auto other = [&](double x, double y, double h) {
    return cover_centres(torch::tensor({x, y, std::cos(h), std::sin(h), 0.0}, torch::kFloat64), size);
  };
  const auto rr = cover_radius(size);
  // Side by side 1.5 m apart: aligned circles overlap by 2r - 1.5.
  EXPECT_NEAR(cover_overlap(ego, rr, other(0.0, 1.5, 0.0), rr).item<double>(), 2 * r - 1.5, 1e-12);
  // Crossing at right angles 3 m ahead: nearest circles (4/3, 0) and (3, 0).
  EXPECT_NEAR(cover_overlap(ego, rr, other(3.0, 0.0, M_PI / 2), rr).item<double>(), 2 * r - (3.0 - 4.0 / 3.0),
              1e-12);
  EXPECT_EQ(cover_overlap(ego, rr, other(0.0, 10.0, 0.0), rr).item<double>(), 0.0);
}

// The reward's shapes (candidates x agents x steps x circles): with nothing for autograd to
// record the overlap is one loop, bit for bit the op path's (taken here because an input
// requires grad); a NaN centre stays NaN.
TEST(TensorGeometry, CoverOverlapLoopEqualsTheOpPathBitForBit) {
  torch::manual_seed(5);
  for (const auto dtype : {torch::kFloat32, torch::kFloat64}) {
    const auto opts = torch::TensorOptions().dtype(dtype);
    auto ego = torch::randn({7, 1, 9, kCoverCircles, 2}, opts) * 4.0;
    const auto others = torch::randn({1, 5, 9, kCoverCircles, 2}, opts) * 4.0;
    const auto ego_r = torch::tensor(1.3, opts), other_r = torch::rand({5, 1}, opts) + 0.5;
    ego[3][0][2][1][0] = std::numeric_limits<double>::quiet_NaN();
    const auto op = cover_overlap(ego.clone().requires_grad_(true), ego_r, others, other_r).detach();
    torch::NoGradGuard no_grad;
    const auto loop = cover_overlap(ego, ego_r, others, other_r);
    ASSERT_EQ(loop.sizes(), (torch::IntArrayRef{7, 5, 9}));
    EXPECT_TRUE(torch::isnan(loop[3][2][2]).all().item<bool>());
    EXPECT_TRUE(torch::equal(torch::nan_to_num(loop, -1.0), torch::nan_to_num(op, -1.0)));
    EXPECT_GT((loop > 0).sum().item<long>(), 0);  // some pairs touch, some do not
    EXPECT_GT((loop == 0).sum().item<long>(), 0);
  }
}

TEST(TensorGeometry, Angles) {
  const auto s = torch::tensor({{0.0, 0.0, std::cos(3.0), std::sin(3.0), 0.0}}, torch::kFloat64);
  EXPECT_NEAR(heading_of(s)[0].item<double>(), 3.0, 1e-12);
  const auto w = wrap_angle(torch::tensor({3.5, -3.5, 0.2, 7.0}, torch::kFloat64));
  EXPECT_NEAR(w[0].item<double>(), 3.5 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(w[1].item<double>(), -3.5 + 2 * M_PI, 1e-12);
  EXPECT_NEAR(w[2].item<double>(), 0.2, 1e-12);
  EXPECT_NEAR(w[3].item<double>(), 7.0 - 2 * M_PI, 1e-12);
}

}  // namespace
}  // namespace imapsim::planners
