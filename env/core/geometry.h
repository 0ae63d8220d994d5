#pragma once
// Plain 2-D geometry used across the engine. Units: metres and radians.
#include <cmath>

namespace imapsim {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  friend Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
  friend Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
  friend Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
  friend bool operator==(Vec2 a, Vec2 b) = default;
  double norm() const { return std::hypot(x, y); }
  double dot(Vec2 o) const { return x * o.x + y * o.y; }
  double cross(Vec2 o) const { return x * o.y - y * o.x; }
};

// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// Absolute angle between two directions, in [0, pi].
inline double angle_between(Vec2 a, Vec2 b) { return std::fabs(std::atan2(a.cross(b), a.dot(b))); }

// Rigid 2-D transform p' = R(yaw) p + t. Used to re-centre scenes on the ego.
struct Se2 {
  double yaw_rad = 0.0;
  Vec2 translation_m;

  Vec2 apply(Vec2 p) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {c * p.x - s * p.y + translation_m.x, s * p.x + c * p.y + translation_m.y};
  }
  Vec2 rotate(Vec2 v) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {c * v.x - s * v.y, s * v.x + c * v.y};
  }
  // The transform that maps `pose_origin` (position, heading) to the origin facing +x.
  static Se2 to_frame_of(Vec2 origin, double heading_rad) {
    Se2 t;
    t.yaw_rad = -heading_rad;
    const Vec2 r = t.rotate(origin);
    t.translation_m = {-r.x, -r.y};
    return t;
  }
  Se2 inverse() const {
    Se2 t;
    t.yaw_rad = -yaw_rad;
    const Vec2 r = t.rotate(translation_m);
    t.translation_m = {-r.x, -r.y};
    return t;
  }
};

}  // namespace imapsim
