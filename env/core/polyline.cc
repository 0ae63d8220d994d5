#include "env/core/polyline.h"

#include <algorithm>
#include <cmath>

namespace imapsim {

SegmentPoint closest_on_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  const double len2 = d.dot(d);
  const double u = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return {u, a + u * d};
}

PolylinePoint closest_on_polyline(std::span<const Vec2> points, Vec2 p, int first, int last) {
  PolylinePoint best;
  if (points.size() == 1) {
    best.segment = 0;
    best.point = points[0];
    best.distance_m = (p - points[0]).norm();
    return best;
  }
  const int segments = static_cast<int>(points.size()) - 1;
  first = std::max(first, 0);
  last = std::min(last, segments - 1);
  // Squared distances while searching (std::hypot per segment costs several times a dot
  // product); the winner's distance is its hypot.
  double best2 = std::numeric_limits<double>::infinity();
  for (int k = first; k <= last; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const SegmentPoint c = closest_on_segment(p, points[uk], points[uk + 1]);
    const Vec2 e = p - c.point;
    const double d2 = e.dot(e);
    if (d2 < best2) best2 = d2, best = {k, c.u, c.point, 0.0};
  }
  if (best.segment >= 0) best.distance_m = (p - best.point).norm();
  return best;
}

Vec2 smoothed_direction(std::span<const Vec2> points, int segment, double span_m) {
  const int n = static_cast<int>(points.size());
  int lo = segment, hi = segment + 1;
  double span = 0.0;
  while ((lo > 0 || hi < n - 1) && span < 2.0 * span_m) {
    if (lo > 0) --lo;
    if (hi < n - 1) ++hi;
    span = (points[static_cast<std::size_t>(hi)] - points[static_cast<std::size_t>(lo)]).norm();
  }
  const Vec2 d = points[static_cast<std::size_t>(hi)] - points[static_cast<std::size_t>(lo)];
  const double len = std::sqrt(d.dot(d));
  return len > 1e-12 ? (1.0 / len) * d : Vec2{1, 0};
}

}  // namespace imapsim
