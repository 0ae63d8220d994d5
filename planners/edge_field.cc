#include "planners/edge_field.h"

#include <algorithm>
#include <cmath>

#include "env/core/error.h"

namespace imapsim::planners {

EdgeField::EdgeField(const torch::Tensor& segments, double cx, double cy, const EdgeFieldConfig& c) : config_(c) {
  IMAPSIM_CHECK(segments.dim() == 2 && segments.size(1) == 4, "edge segments must be [S, 4], got ",
                segments.sizes());
  IMAPSIM_CHECK(c.cell_m > 0.0 && c.half_extent_m > c.cell_m && c.cap_m > 0.0, "edge field: cell ", c.cell_m,
                " m, half extent ", c.half_extent_m, " m, cap ", c.cap_m, " m");
  n_ = static_cast<long>(std::ceil(2.0 * c.half_extent_m / c.cell_m)) + 1;
  x0_m_ = cx - c.half_extent_m, y0_m_ = cy - c.half_extent_m;
  std::vector<float> dist(static_cast<std::size_t>(n_ * n_), static_cast<float>(c.cap_m));
  const auto seg = segments.detach().to(torch::kFloat64).contiguous();
  const auto acc = seg.accessor<double, 2>();
  // Each segment only touches the cells within cap_m of it: its bounding box grown by cap_m.
  for (long s = 0; s < seg.size(0); ++s) {
    const double ax = acc[s][0], ay = acc[s][1], bx = acc[s][2], by = acc[s][3];
    const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    const auto cell_range = [&](double lo, double hi, double origin) {
      const long i0 = static_cast<long>(std::floor((lo - c.cap_m - origin) / c.cell_m));
      const long i1 = static_cast<long>(std::ceil((hi + c.cap_m - origin) / c.cell_m));
      return std::pair<long, long>{std::max<long>(i0, 0), std::min<long>(i1, n_ - 1)};
    };
    const auto [ix0, ix1] = cell_range(std::min(ax, bx), std::max(ax, bx), x0_m_);
    const auto [iy0, iy1] = cell_range(std::min(ay, by), std::max(ay, by), y0_m_);
    for (long iy = iy0; iy <= iy1; ++iy) {
      const double py = y0_m_ + iy * c.cell_m;
      for (long ix = ix0; ix <= ix1; ++ix) {
        const double px = x0_m_ + ix * c.cell_m;
        const double t = len2 > 0.0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0) : 0.0;
        const double d = std::hypot(px - (ax + t * dx), py - (ay + t * dy));
        float& cell = dist[static_cast<std::size_t>(iy * n_ + ix)];
        cell = std::min(cell, static_cast<float>(d));
      }
    }
  }
  field_ = (c.cap_m - torch::from_blob(dist.data(), {1, 1, n_, n_}, torch::kFloat32)).clone();
}

torch::Tensor EdgeField::distance(const torch::Tensor& points) const {
  IMAPSIM_CHECK(!empty(), "EdgeField::distance on an empty field");
  IMAPSIM_CHECK(points.size(-1) == 2, "points must end in 2, got ", points.sizes());
  const auto shape = points.sizes().vec();
  const auto flat = points.reshape({1, -1, 1, 2}).to(torch::kFloat32);
  // grid_sample with align_corners: -1 and +1 are the centres of the first and last cells.
  const double span = static_cast<double>(n_ - 1) * config_.cell_m;
  auto gx = (flat.select(-1, 0) - x0_m_) * (2.0 / span) - 1.0;
  auto gy = (flat.select(-1, 1) - y0_m_) * (2.0 / span) - 1.0;
  const auto grid = torch::stack({gx, gy}, -1);
  namespace F = torch::nn::functional;
  const auto v = F::grid_sample(field_, grid,
                                F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kZeros).align_corners(true));
  std::vector<long> out(shape.begin(), shape.end() - 1);
  return (config_.cap_m - v.reshape(out)).to(points.scalar_type());
}

}  // namespace imapsim::planners
