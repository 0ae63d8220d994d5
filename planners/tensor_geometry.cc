#include "planners/tensor_geometry.h"

#include "env/core/error.h"

namespace imapsim::planners {

torch::Tensor point_segment_distances(const torch::Tensor& points, const torch::Tensor& segments) {
  IMAPSIM_CHECK(points.size(-1) == 2, "points must end in 2, got ", points.sizes());
  IMAPSIM_CHECK(segments.dim() == 2 && segments.size(1) == 4, "segments must be [S, 4], got ",
                segments.sizes());
  const auto p = points.unsqueeze(-2);                // [..., 1, 2]
  const auto a = segments.narrow(1, 0, 2);            // [S, 2]
  const auto d = segments.narrow(1, 2, 2) - a;        // [S, 2]
  const auto len2 = (d * d).sum(-1);                  // [S]
  const auto ap = p - a;                              // [..., S, 2]
  // Projection parameter clamped to the segment; a zero-length segment projects onto its start.
  auto t = (ap * d).sum(-1) / len2.clamp_min(1e-12);
  t = t.clamp(0.0, 1.0);
  const auto closest = a + t.unsqueeze(-1) * d;
  return (p - closest).pow(2).sum(-1).sqrt();
}

torch::Tensor polyline_segments(const torch::Tensor& polyline) {
  IMAPSIM_CHECK(polyline.dim() == 2 && polyline.size(1) == 2 && polyline.size(0) >= 1,
                "polyline must be [P, 2] with P >= 1, got ", polyline.sizes());
  if (polyline.size(0) == 1) return torch::cat({polyline, polyline}, 1);
  const long n = polyline.size(0);
  return torch::cat({polyline.narrow(0, 0, n - 1), polyline.narrow(0, 1, n - 1)}, 1);
}

torch::Tensor point_polyline_distance(const torch::Tensor& points, const torch::Tensor& polyline) {
  return std::get<0>(point_segment_distances(points, polyline_segments(polyline.to(points.options())))
                         .min(-1));
}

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
  // [..., n, 1, 2] - [..., 1, n, 2] -> pairwise centre distances [..., n, n].
  const auto d = (ca.unsqueeze(-2) - cb.unsqueeze(-3)).pow(2).sum(-1).sqrt();
  const auto depth = torch::relu((ra + rb).unsqueeze(-1).unsqueeze(-1) - d);
  return std::get<0>(depth.flatten(-2).max(-1));
}

torch::Tensor heading_of(const torch::Tensor& states) {
  return torch::atan2(states.select(-1, 3), states.select(-1, 2));
}

torch::Tensor wrap_angle(const torch::Tensor& angles) { return torch::atan2(torch::sin(angles), torch::cos(angles)); }

}  // namespace imapsim::planners
