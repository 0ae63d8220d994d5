#include "planners/tensor_geometry.h"

#include "env/core/error.h"

#include <cmath>
#include <limits>
#include <vector>

namespace imapsim::planners {

torch::Tensor cover_centres(const torch::Tensor& states, const torch::Tensor& sizes) {
  const auto len = sizes.select(-1, 0);
  const auto n = static_cast<double>(kCoverCircles);
  std::vector<double> offs;
  for (int j = 0; j < kCoverCircles; ++j) offs.push_back((2.0 * j + 1.0) / (2.0 * n) - 0.5);
  const auto frac = torch::tensor(offs, states.options());           // [n] fractions of L
  const auto along = len.unsqueeze(-1) * frac;                        // [..., n]
  const auto x = states.select(-1, 0).unsqueeze(-1), y = states.select(-1, 1).unsqueeze(-1);
  const auto c = states.select(-1, 2).unsqueeze(-1), s = states.select(-1, 3).unsqueeze(-1);
  return torch::stack({x + along * c, y + along * s}, -1);
}

torch::Tensor cover_radius(const torch::Tensor& sizes) {
  const auto half_piece = sizes.select(-1, 0) / (2.0 * kCoverCircles);
  const auto half_width = sizes.select(-1, 1) / 2.0;
  return (half_piece * half_piece + half_width * half_width).sqrt();
}

namespace {

// The op path below makes about ten broadcasting passes over [..., n, n] (a CEM iteration's 32
// candidates x 8 agents x 30 steps x 9 circle pairs), strided and allocated one by one; with
// nothing for autograd to record, one loop over the broadcast pairs does the same operations in
// the same order (so the same bits: IEEE subtraction, products, sum and sqrt, then a max).
template <typename T>
void overlap_loop(const T* ca, long na, const T* cb, long nb, const T* radius_sum, long pairs, T* out) {
  for (long q = 0; q < pairs; ++q) {
    const T* a = ca + q * na * 2;
    const T* b = cb + q * nb * 2;
    T best = -std::numeric_limits<T>::infinity();
    for (long i = 0; i < na; ++i)
      for (long j = 0; j < nb; ++j) {
        const T dx = a[2 * i] - b[2 * j], dy = a[2 * i + 1] - b[2 * j + 1];
        const T gap = radius_sum[q] - std::sqrt(dx * dx + dy * dy);
        const T depth = gap < T(0) ? T(0) : gap;  // relu: NaN stays NaN
        if (depth > best || std::isnan(depth)) best = depth;
      }
    out[q] = best;
  }
}

bool overlap_runs_as_loop(std::initializer_list<const torch::Tensor*> ts) {
  const auto type = (*ts.begin())->scalar_type();
  if (type != torch::kFloat32 && type != torch::kFloat64) return false;
  for (const auto* t : ts) {
    if (!t->device().is_cpu() || t->scalar_type() != type) return false;
    if (torch::GradMode::is_enabled() && t->requires_grad()) return false;
  }
  return true;
}

}  // namespace

torch::Tensor cover_overlap(const torch::Tensor& ca, const torch::Tensor& ra, const torch::Tensor& cb,
                            const torch::Tensor& rb) {
  if (ca.dim() >= 2 && cb.dim() >= 2 && ca.size(-1) == 2 && cb.size(-1) == 2 && ca.size(-2) > 0 && cb.size(-2) > 0 &&
      overlap_runs_as_loop({&ca, &ra, &cb, &rb})) {
    const auto lead_a = ca.sizes().slice(0, ca.dim() - 2), lead_b = cb.sizes().slice(0, cb.dim() - 2);
    const auto radius_sum = ra + rb;
    const std::vector<std::int64_t> lead = at::infer_size(at::infer_size(lead_a, lead_b), radius_sum.sizes());
    auto with = [&](long n) {
      std::vector<std::int64_t> shape = lead;
      shape.insert(shape.end(), {n, 2});
      return shape;
    };
    const long na = ca.size(-2), nb = cb.size(-2);
    const auto a = ca.expand(with(na)).contiguous(), b = cb.expand(with(nb)).contiguous();
    const auto r = radius_sum.expand(lead).contiguous();
    auto out = torch::empty(lead, ca.options());
    if (ca.scalar_type() == torch::kFloat32)
      overlap_loop(a.data_ptr<float>(), na, b.data_ptr<float>(), nb, r.data_ptr<float>(), out.numel(),
                   out.data_ptr<float>());
    else
      overlap_loop(a.data_ptr<double>(), na, b.data_ptr<double>(), nb, r.data_ptr<double>(), out.numel(),
                   out.data_ptr<double>());
    return out;
  }
  // Pairwise centre distances [..., n, n] per coordinate (see learning::point_segment_sq_distances).
  const auto dx = ca.select(-1, 0).unsqueeze(-1) - cb.select(-1, 0).unsqueeze(-2);
  const auto dy = ca.select(-1, 1).unsqueeze(-1) - cb.select(-1, 1).unsqueeze(-2);
  const auto d = (dx * dx + dy * dy).sqrt_();
  const auto depth = torch::relu((ra + rb).unsqueeze(-1).unsqueeze(-1) - d);
  return std::get<0>(depth.flatten(-2).max(-1));
}

torch::Tensor heading_of(const torch::Tensor& states) {
  return torch::atan2(states.select(-1, 3), states.select(-1, 2));
}

torch::Tensor wrap_angle(const torch::Tensor& angles) { return torch::atan2(torch::sin(angles), torch::cos(angles)); }

}  // namespace imapsim::planners
