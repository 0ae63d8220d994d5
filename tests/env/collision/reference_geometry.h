#pragma once
// Independent reference geometry for the collision tests: a separating-axis test and a
// brute-force polygon distance on oriented boxes, written without FCL.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "env/env_state.h"

namespace imapsim::testing {

inline constexpr double kRefInf = std::numeric_limits<double>::infinity();

inline OrientedBox make_box(double x, double y, double heading_rad, double length_m, double width_m) {
  OrientedBox b;
  b.center_m = {x, y};
  b.cos_heading = std::cos(heading_rad);
  b.sin_heading = std::sin(heading_rad);
  b.length_m = length_m;
  b.width_m = width_m;
  return b;
}

inline std::array<Vec2, 4> corners(const OrientedBox& b) {
  const Vec2 u{b.cos_heading, b.sin_heading}, v{-b.sin_heading, b.cos_heading};
  const double hl = 0.5 * b.length_m, hw = 0.5 * b.width_m;
  const Vec2 c = b.center_m;
  return {c + hl * u + hw * v, c - hl * u + hw * v, c - hl * u - hw * v, c + hl * u - hw * v};
}

// Largest signed separation over the four edge normals: > 0 means a separating axis exists
// (boxes apart); < 0 means overlap, and then -value is the minimum translation distance.
inline double sat_separation(const OrientedBox& a, const OrientedBox& b) {
  const auto ca = corners(a), cb = corners(b);
  const Vec2 axes[4] = {{a.cos_heading, a.sin_heading}, {-a.sin_heading, a.cos_heading},
                        {b.cos_heading, b.sin_heading}, {-b.sin_heading, b.cos_heading}};
  double best = -kRefInf;
  for (const Vec2& n : axes) {
    double amin = kRefInf, amax = -kRefInf, bmin = kRefInf, bmax = -kRefInf;
    for (const Vec2& p : ca) amin = std::min(amin, p.dot(n)), amax = std::max(amax, p.dot(n));
    for (const Vec2& p : cb) bmin = std::min(bmin, p.dot(n)), bmax = std::max(bmax, p.dot(n));
    // Separation along n: positive gap, or minus the shift needed to separate along n.
    const double sep = std::max(bmin - amax, amin - bmax);
    const double push = std::min(amax - bmin, bmax - amin);
    best = std::max(best, sep > 0 ? sep : -push);
  }
  return best;
}

inline double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  if (d.dot(d) == 0.0) return (p - a).norm();  // zero-size boxes have point edges
  const double t = std::clamp((p - a).dot(d) / d.dot(d), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

// Signed distance by brute force: vertex-to-edge minimum when apart, SAT depth when not.
inline double reference_distance(const OrientedBox& a, const OrientedBox& b) {
  const double sep = sat_separation(a, b);
  if (sep <= 0) return sep;
  const auto ca = corners(a), cb = corners(b);
  double best = kRefInf;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      best = std::min(best, point_segment_distance(ca[i], cb[j], cb[(j + 1) % 4]));
      best = std::min(best, point_segment_distance(cb[i], ca[j], ca[(j + 1) % 4]));
    }
  return best;
}

}  // namespace imapsim::testing
