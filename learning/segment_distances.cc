#include "learning/segment_distances.h"

#include "env/core/error.h"

namespace imapsim::learning {

// Written per coordinate so that every op is elementwise over [..., S]: with [..., S, 2] tensors
// and sums over the last dimension of size 2 the same computation took 3.6x the CPU time
// (128 x 50 x 3 points x 1,000 segments: 5.3 s vs 1.5 s on the development machine, 1 thread,
// under load).
torch::Tensor point_segment_sq_distances(const torch::Tensor& points, const torch::Tensor& segments) {
  IMAPSIM_CHECK(points.size(-1) == 2, "points must end in 2, got ", points.sizes());
  IMAPSIM_CHECK(segments.dim() >= 2 && segments.size(-1) == 4, "segments must be [..., S, 4], got ",
                segments.sizes());
  const auto seg = segments.to(points.options());
  const auto ax = seg.select(-1, 0), ay = seg.select(-1, 1);
  const auto dx = seg.select(-1, 2) - ax, dy = seg.select(-1, 3) - ay;  // [..., S]
  // A zero-length segment projects onto its start (t = 0).
  const auto inv_len2 = 1.0 / (dx * dx + dy * dy).clamp_min(1e-12);
  const auto px = points.select(-1, 0).unsqueeze(-1), py = points.select(-1, 1).unsqueeze(-1);  // [..., 1]
  auto ex = px - ax, ey = py - ay;                                                              // [..., S]
  auto t = (ex * dx).add_(ey * dy).mul_(inv_len2).clamp_(0.0, 1.0);
  ex.sub_(t * dx);
  ey.sub_(t.mul_(dy));
  return ex.mul_(ex).add_(ey.mul_(ey));
}

torch::Tensor point_segment_distances(const torch::Tensor& points, const torch::Tensor& segments) {
  return point_segment_sq_distances(points, segments).sqrt_();
}

torch::Tensor point_segments_min_distance(const torch::Tensor& points, const torch::Tensor& segments) {
  return std::get<0>(point_segment_sq_distances(points, segments).min(-1)).sqrt_();
}

torch::Tensor polyline_segments(const torch::Tensor& polyline) {
  IMAPSIM_CHECK(polyline.dim() == 2 && polyline.size(1) == 2 && polyline.size(0) >= 1,
                "polyline must be [P, 2] with P >= 1, got ", polyline.sizes());
  if (polyline.size(0) == 1) return torch::cat({polyline, polyline}, 1);
  const long n = polyline.size(0);
  return torch::cat({polyline.narrow(0, 0, n - 1), polyline.narrow(0, 1, n - 1)}, 1);
}

torch::Tensor point_polyline_distance(const torch::Tensor& points, const torch::Tensor& polyline) {
  return point_segments_min_distance(points, polyline_segments(polyline.to(points.options())));
}

}  // namespace imapsim::learning
