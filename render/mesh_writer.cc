#include "render/mesh_writer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "render/bitmap_font.h"

namespace imapsim {

Rgba rgba(Rgb c, float alpha) {
  return {c.r, c.g, c.b, static_cast<std::uint8_t>(std::lround(std::clamp(alpha, 0.0f, 1.0f) * 255))};
}

Rgb mix(Rgb a, Rgb b, double t) {
  auto m = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround((1.0 - t) * x + t * y));
  };
  return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

// A miter longer than 2 half-widths is cut back, which leaves a small notch at very sharp
// turns: invisible at these widths. Anti-aliasing without multisampling: a one-pixel band on
// each side fades the alpha to 0 (vertex colours interpolate it), the way vector renderers
// feather hairlines. It costs a few more triangles instead of 4x the pixels.
void MeshWriter::polyline(const std::vector<Vec2>& p, double width, Rgba col, bool closed) {
  const std::size_t n = p.size();
  if (n < 2 || !visible(p, width)) return;
  // Lines thinner than a pixel are drawn one pixel wide at proportionally lower alpha.
  Rgba core = col;
  if (width < 1.0) core.a = static_cast<std::uint8_t>(std::lround(core.a * width)), width = 1.0;
  const double inner = 0.5 * width - 0.5, outer = 0.5 * width + 0.5;
  Rgba clear = core;
  clear.a = 0;
  auto normal = [&](std::size_t i, std::size_t j) -> Vec2 {
    const Vec2 d = p[j] - p[i];
    const double len = d.norm();
    if (len < 1e-9) return {0, 0};
    return {-d.y / len, d.x / len};
  };
  offsets_.resize(n);  // miter direction scaled for a half-width of 1
  for (std::size_t i = 0; i < n; ++i) {
    const bool has_prev = closed || i > 0, has_next = closed || i + 1 < n;
    const Vec2 n0 = has_prev ? normal((i + n - 1) % n, i) : Vec2{};
    const Vec2 n1 = has_next ? normal(i, (i + 1) % n) : Vec2{};
    Vec2 m = n0 + n1;
    const double mlen = m.norm();
    if (mlen < 1e-9) {
      offsets_[i] = has_next && n1.norm() > 0 ? n1 : n0;
      continue;
    }
    m = (1.0 / mlen) * m;
    const Vec2 ref = has_next && n1.norm() > 0 ? n1 : n0;
    const double cosang = std::max(m.dot(ref), 0.5);  // miter limit 2
    offsets_[i] = (1.0 / cosang) * m;
  }
  const std::size_t segments = closed ? n : n - 1;
  for (std::size_t s = 0; s < segments; ++s) {
    const std::size_t i = s, j = (s + 1) % n;
    if ((p[j] - p[i]).norm() < 1e-9) continue;
    const Vec2 oi = offsets_[i], oj = offsets_[j];
    if (inner > 0)
      quad(p[i] + inner * oi, p[j] + inner * oj, p[j] - inner * oj, p[i] - inner * oi, core);
    // Feather bands: alpha `core` on the inner edge, 0 on the outer one.
    gradient_quad(p[i] + inner * oi, p[j] + inner * oj, p[j] + outer * oj, p[i] + outer * oi, core, clear);
    gradient_quad(p[i] - inner * oi, p[j] - inner * oj, p[j] - outer * oj, p[i] - outer * oi, core, clear);
  }
}

void MeshWriter::gradient_quad(Vec2 a, Vec2 b, Vec2 c, Vec2 d, Rgba ab, Rgba cd) {
  vertex(a, ab), vertex(b, ab), vertex(c, cd);
  vertex(a, ab), vertex(c, cd), vertex(d, cd);
}

void MeshWriter::dashed(const std::vector<Vec2>& p, double width, Rgba col, double dash_px, double gap_px) {
  if (p.size() < 2 || !visible(p, width)) return;
  std::vector<Vec2> dash;
  bool on = true;
  double left = dash_px;
  dash.push_back(p[0]);
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    Vec2 a = p[i];
    const Vec2 b = p[i + 1];
    double seg = (b - a).norm();
    while (seg > 1e-9) {
      const double step = std::min(seg, left);
      const Vec2 q = a + (step / seg) * (b - a);
      if (on) dash.push_back(q);
      seg -= step;
      left -= step;
      a = q;
      if (left <= 1e-9) {
        if (on) polyline(dash, width, col);
        dash.clear();
        on = !on;
        left = on ? dash_px : gap_px;
        if (on) dash.push_back(a);
      }
    }
  }
  if (on && dash.size() >= 2) polyline(dash, width, col);
}

void MeshWriter::text(std::string_view s, double x, double y, int scale, Rgba col) {
  for (std::size_t k = 0; k < s.size(); ++k) {
    const font::Glyph& g = font::glyph(s[k]);
    const double gx = x + static_cast<double>(k) * font::kGlyphAdvance * scale;
    for (int r = 0; r < font::kGlyphHeight; ++r)
      for (int c = 0; c < font::kGlyphWidth; ++c)
        if (g.rows[r] & (1u << (font::kGlyphWidth - 1 - c)))
          rect(gx + c * scale, y + r * scale, gx + (c + 1) * scale, y + (r + 1) * scale, col);
  }
}

bool MeshWriter::visible(const std::vector<Vec2>& p, double margin) const {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const Vec2& q : p) {
    x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
    y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
  }
  return x1 >= -margin && y1 >= -margin && x0 <= width_ + margin && y0 <= height_ + margin;
}

std::vector<Vec2> regular_polygon(Vec2 centre, double radius, int sides, double phase_rad) {
  std::vector<Vec2> p;
  p.reserve(sides);
  for (int k = 0; k < sides; ++k) {
    const double a = phase_rad + 2.0 * std::numbers::pi * k / sides;
    p.push_back(centre + radius * Vec2{std::cos(a), std::sin(a)});
  }
  return p;
}

}  // namespace imapsim
