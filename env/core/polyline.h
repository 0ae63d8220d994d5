#pragma once
// Nearest points on segments and polylines: the one projection every part of the simulator uses
// (the road graph, the IDM's lane paths, the planners' reference paths, the progress metric, the
// map loaders), so that they agree to the bit on where a point lies along a line.
#include <climits>
#include <limits>
#include <span>

#include "env/core/geometry.h"

namespace imapsim {

// The point of segment [a, b] nearest to p, at fraction u in [0, 1] from a (0 for a segment of
// zero length).
struct SegmentPoint {
  double u = 0.0;
  Vec2 point;
};
SegmentPoint closest_on_segment(Vec2 p, Vec2 a, Vec2 b);

// The point of a polyline nearest to p, searched over segments first..last (segment k joins
// points k and k + 1; the range is clipped to the polyline). The first segment wins a tie. A
// one-point polyline answers that point as segment 0; an empty search answers segment -1 at an
// infinite distance.
struct PolylinePoint {
  int segment = -1;
  double u = 0.0;
  Vec2 point;
  double distance_m = std::numeric_limits<double>::infinity();
};
PolylinePoint closest_on_polyline(std::span<const Vec2> points, Vec2 p, int first = 0, int last = INT_MAX);

// Unit direction of a polyline around segment `segment`, the chord from about span_m before it
// to span_m after it: WOMD's points are ~0.5 m apart and jitter, so one segment's direction is
// noisy. (1, 0) for a polyline whose points coincide.
Vec2 smoothed_direction(std::span<const Vec2> points, int segment, double span_m = 2.0);

}  // namespace imapsim
