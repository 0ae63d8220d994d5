#pragma once
// The triangle writer behind build_frame_mesh: lines of exact pixel width, dashes, fills and
// bitmap text as coloured triangles in pixel space. Shared by the frame, its traffic-light
// markers and its legend so they all look alike.
#include <cstdint>
#include <string_view>
#include <vector>

#include "env/core/geometry.h"
#include "render/frame_mesh.h"
#include "render/style.h"

namespace imapsim {

struct Rgba {
  std::uint8_t r, g, b, a;
};

Rgba rgba(Rgb c, float alpha = 1.0f);
Rgb mix(Rgb a, Rgb b, double t);  // (1 - t) a + t b

// Appends triangles to a FrameMesh; owns the viewport test.
class MeshWriter {
 public:
  MeshWriter(FrameMesh& mesh, int width, int height) : mesh_(mesh), width_(width), height_(height) {}

  void triangle(Vec2 a, Vec2 b, Vec2 c, Rgba col) {
    vertex(a, col);
    vertex(b, col);
    vertex(c, col);
  }
  void quad(Vec2 a, Vec2 b, Vec2 c, Vec2 d, Rgba col) {  // a b c d in order around the quad
    triangle(a, b, c, col);
    triangle(a, c, d, col);
  }
  void rect(double x0, double y0, double x1, double y1, Rgba col) {
    quad({x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, col);
  }
  // Convex polygon as a fan.
  void fan(const std::vector<Vec2>& p, Rgba col) {
    for (std::size_t i = 1; i + 1 < p.size(); ++i) triangle(p[0], p[i], p[i + 1], col);
  }

  // A polyline of `width` pixels with mitred joins, feathered by one pixel on each side
  // (see the .cc for why).
  void polyline(const std::vector<Vec2>& p, double width, Rgba col, bool closed = false);
  // Quad a b c d whose edge a-b has colour `ab` and edge c-d colour `cd`.
  void gradient_quad(Vec2 a, Vec2 b, Vec2 c, Vec2 d, Rgba ab, Rgba cd);
  // Dashes of dash_px on, gap_px off along the polyline.
  void dashed(const std::vector<Vec2>& p, double width, Rgba col, double dash_px, double gap_px);
  // 5x7 bitmap text with its top-left corner at (x, y), each font pixel scale x scale.
  void text(std::string_view s, double x, double y, int scale, Rgba col);
  // True when the bounding box of p, grown by margin, meets the frame.
  bool visible(const std::vector<Vec2>& p, double margin) const;

 private:
  void vertex(Vec2 p, Rgba c) {
    mesh_.xy.push_back(static_cast<float>(p.x));
    mesh_.xy.push_back(static_cast<float>(p.y));
    mesh_.rgba.insert(mesh_.rgba.end(), {c.r, c.g, c.b, c.a});
  }
  FrameMesh& mesh_;
  int width_, height_;
  std::vector<Vec2> offsets_;
};

// A regular polygon of `sides` around centre (a disc for 12 or more), first vertex at
// angle `phase_rad` (pixel space, y down).
std::vector<Vec2> regular_polygon(Vec2 centre, double radius, int sides, double phase_rad = 0.0);

}  // namespace imapsim
