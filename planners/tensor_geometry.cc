#include "planners/tensor_geometry.h"

#include "env/core/error.h"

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

torch::Tensor cover_overlap(const torch::Tensor& ca, const torch::Tensor& ra, const torch::Tensor& cb,
                            const torch::Tensor& rb) {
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
