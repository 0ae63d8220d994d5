#include "env/io/commonroad/commonroad_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "env/core/error.h"
#include "env/core/polyline.h"
#include "env/io/plausible_bounds.h"

namespace imapsim::commonroad {

namespace {

using io::kMaxAbsCoordinateM;

enum Side { kLeft = 0, kRight = 1 };

const std::vector<Vec2>& bound(const RawLanelet& l, int side) {
  return side == kLeft ? l.left.points_m : l.right.points_m;
}

double length_of(const std::vector<Vec2>& p) {
  double s = 0;
  for (std::size_t i = 1; i < p.size(); ++i) s += (p[i] - p[i - 1]).norm();
  return s;
}

// The point at arc-length fraction u in [0, 1] of a polyline of positive length.
Vec2 at_fraction(const std::vector<Vec2>& p, double total, double u) {
  const double target = u * total;
  double s = 0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double len = (p[i] - p[i - 1]).norm();
    if (len > 0 && s + len >= target) return p[i - 1] + ((target - s) / len) * (p[i] - p[i - 1]);
    s += len;
  }
  return p.back();
}

// The bound of a neighbouring lanelet that faces this one.
struct Facing {
  int lanelet = -1;  // index
  int side = kLeft;
};

// Two bounds are one line when every vertex of each lies on the other (within the tolerance):
// neighbours often sample their shared bound with different vertices.
bool same_line(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  for (const Vec2& p : a)
    if (closest_on_polyline(b, p).distance_m > kSharedBoundToleranceM) return false;
  for (const Vec2& p : b)
    if (closest_on_polyline(a, p).distance_m > kSharedBoundToleranceM) return false;
  return true;
}

struct Box {
  Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Vec2 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  explicit Box(const std::vector<Vec2>& points) {
    for (const Vec2& p : points) lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)}, hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  bool overlaps(const Box& o) const { return lo.x <= o.hi.x && o.lo.x <= hi.x && lo.y <= o.hi.y && o.lo.y <= hi.y; }
};

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

// Segments ab and cd cross properly: each straddles the other's line (touching is no crossing).
bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

bool polylines_cross(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
  for (std::size_t i = 1; i < p.size(); ++i)
    for (std::size_t j = 1; j < q.size(); ++j)
      if (segments_cross(p[i - 1], p[i], q[j - 1], q[j])) return true;
  return false;
}

// Lane centres (from the given vertices) with their boxes, for the junction test.
struct Centres {
  std::vector<std::vector<Vec2>> lines;
  std::vector<Box> boxes;
  explicit Centres(const std::vector<RawLanelet>& lanelets) {
    for (const RawLanelet& l : lanelets) {
      lines.push_back(centre_line(l.left.points_m, l.right.points_m));
      boxes.emplace_back(lines.back());
    }
  }
  // True when `bound` of lanelet `own` crosses another lanelet's centre: it lies inside a
  // junction, where turning lanes overlap.
  bool crossed_by_other(int own, const std::vector<Vec2>& bound) const {
    const Box box(bound);
    for (int j = 0; j < static_cast<int>(lines.size()); ++j)
      if (j != own && box.overlaps(boxes[j]) && polylines_cross(bound, lines[j])) return true;
    return false;
  }
};

std::string where(const RawLanelet& l, const std::string& source) {
  return detail::concat(source, ": lanelet ", l.id, " (line ", l.line, "): ");
}

void check_bound(const RawLanelet& l, int side, const std::string& source) {
  const char* name = side == kLeft ? "leftBound" : "rightBound";
  const LaneletBound& b = side == kLeft ? l.left : l.right;
  if (!b.present) IMAPSIM_FAIL(where(l, source), "missing <", name, ">");
  if (b.points_m.size() < 2) IMAPSIM_FAIL(where(l, source), "<", name, "> has ", b.points_m.size(), " point(s), needs at least 2");
  for (std::size_t i = 0; i < b.points_m.size(); ++i)
    if (std::abs(b.points_m[i].x) > kMaxAbsCoordinateM || std::abs(b.points_m[i].y) > kMaxAbsCoordinateM)
      IMAPSIM_FAIL(where(l, source), "<", name, "> point ", i, " (", b.points_m[i].x, ", ", b.points_m[i].y,
                   ") is beyond 1e6 m");
  if (length_of(b.points_m) <= 0) IMAPSIM_FAIL(where(l, source), "<", name, "> has zero length");
}

}  // namespace

std::vector<Vec2> densify(const std::vector<Vec2>& points, double max_spacing_m) {
  std::vector<Vec2> out;
  out.reserve(points.size() * 4);
  for (const Vec2& p : points) {
    if (out.empty()) {
      out.push_back(p);
      continue;
    }
    const Vec2 a = out.back();
    const double len = (p - a).norm();
    if (len <= 1e-9) continue;
    const int pieces = static_cast<int>(std::ceil(len / max_spacing_m - 1e-9));
    for (int k = 1; k < pieces; ++k) out.push_back(a + (static_cast<double>(k) / pieces) * (p - a));
    out.push_back(p);
  }
  return out;
}

std::vector<Vec2> centre_line(const std::vector<Vec2>& left, const std::vector<Vec2>& right) {
  std::vector<Vec2> out;
  if (left.size() == right.size()) {
    out.reserve(left.size());
    for (std::size_t i = 0; i < left.size(); ++i) out.push_back(0.5 * (left[i] + right[i]));
    return out;
  }
  const std::size_t n = std::max(left.size(), right.size());
  const double ll = length_of(left), lr = length_of(right);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) / static_cast<double>(n - 1);
    out.push_back(0.5 * (at_fraction(left, ll, u) + at_fraction(right, lr, u)));
  }
  return out;
}

std::vector<Polyline> lanelets_to_polylines(const std::vector<RawLanelet>& lanelets, const std::string& source) {
  std::unordered_map<std::int64_t, int> index;
  for (int i = 0; i < static_cast<int>(lanelets.size()); ++i) {
    const RawLanelet& l = lanelets[i];
    if (!index.emplace(l.id, i).second)
      IMAPSIM_FAIL(where(l, source), "duplicate lanelet id (also at line ", lanelets[index[l.id]].line, ")");
  }
  auto resolve = [&](const RawLanelet& l, std::int64_t ref, const char* what) {
    const auto it = index.find(ref);
    if (it == index.end()) IMAPSIM_FAIL(where(l, source), "<", what, " ref=\"", ref, "\"> names no lanelet of this file");
    return it->second;
  };

  // Who faces each bound: the lanelet's own adjacentLeft/Right, else a lanelet that names it
  // as its neighbour (CommonRoad files do not always record adjacency both ways).
  std::vector<std::array<Facing, 2>> facing(lanelets.size());
  for (int i = 0; i < static_cast<int>(lanelets.size()); ++i) {
    const RawLanelet& l = lanelets[i];
    check_bound(l, kLeft, source);
    check_bound(l, kRight, source);
    for (const auto ref : l.successors) resolve(l, ref, "successor");
    for (const auto ref : l.predecessors) resolve(l, ref, "predecessor");
    for (int side : {kLeft, kRight}) {
      const auto& adjacent = side == kLeft ? l.adjacent_left : l.adjacent_right;
      if (!adjacent) continue;
      const int j = resolve(l, adjacent->ref, side == kLeft ? "adjacentLeft" : "adjacentRight");
      // Same direction: my left faces its right. Opposite: my left faces its left, reversed.
      const int other_side = adjacent->same_direction ? 1 - side : side;
      facing[i][side] = {j, other_side};
      if (facing[j][other_side].lanelet < 0) facing[j][other_side] = {i, side};
    }
  }

  const Centres centres(lanelets);
  std::vector<Polyline> out;
  out.reserve(lanelets.size() * 3);
  std::vector<std::array<int, 2>> emitted(lanelets.size(), {-1, -1});  // polyline index per bound
  for (int i = 0; i < static_cast<int>(lanelets.size()); ++i) {
    const RawLanelet& l = lanelets[i];
    Polyline lane{l.id, RoadType::kLane, densify(centre_line(l.left.points_m, l.right.points_m), kMaxPointSpacingM)};
    lane.successor_ids = l.successors;
    lane.predecessor_ids = l.predecessors;
    out.push_back(std::move(lane));
    for (int side : {kLeft, kRight}) {
      const Facing f = facing[i][side];
      if (f.lanelet >= 0) {
        // A shared bound is drawn once: skip it when the neighbour's facing bound, already
        // emitted, is the same line.
        const int earlier = emitted[f.lanelet][f.side];
        if (earlier >= 0 && same_line(bound(l, side), bound(lanelets[f.lanelet], f.side))) {
          emitted[i][side] = earlier;
          continue;
        }
      }
      // Inside a junction a bound is neither a curb nor a painted line (WOMD maps have only
      // lane centres there); as a road edge it would put every crossing vehicle offroad.
      if (centres.crossed_by_other(i, bound(l, side))) continue;
      emitted[i][side] = static_cast<int>(out.size());
      out.push_back({l.id, f.lanelet >= 0 ? RoadType::kRoadLine : RoadType::kRoadEdge,
                     densify(bound(l, side), kMaxPointSpacingM)});
    }
  }
  return out;
}

}  // namespace imapsim::commonroad
