#include "render/frame_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "env/core/error.h"
#include "render/bitmap_font.h"
#include "render/legend_mesh.h"
#include "render/mesh_writer.h"
#include "render/signal_marker.h"

namespace imapsim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Drops points that lie within `tolerance_px` of the chord between their kept neighbours.
// WOMD samples roads every ~0.5 m, a few pixels apart at these scales, so straight stretches
// shrink to a handful of segments (several times fewer triangles, same picture).
void simplify(std::vector<Vec2>& p, double tolerance_px) {
  if (p.size() < 3) return;
  std::size_t out = 1, anchor = 0;
  for (std::size_t j = 2; j < p.size(); ++j) {
    const Vec2 d = p[j] - p[anchor];
    const double len = d.norm();
    bool keep_previous = j - anchor > 64 || len < 1e-9;
    for (std::size_t k = anchor + 1; k < j && !keep_previous; ++k)
      keep_previous = std::abs(d.cross(p[k] - p[anchor])) > tolerance_px * len;
    if (keep_previous) {
      anchor = j - 1;
      p[out++] = p[anchor];
    }
  }
  p[out++] = p.back();
  p.resize(out);
}

std::array<Vec2, 4> box_corners(const OrientedBox& b) {  // front-left, front-right, rear-right, rear-left
  const Vec2 f{b.cos_heading * 0.5 * b.length_m, b.sin_heading * 0.5 * b.length_m};
  const Vec2 l{-b.sin_heading * 0.5 * b.width_m, b.cos_heading * 0.5 * b.width_m};
  const Vec2 c = b.center_m;
  return {c + f + l, c + f - l, c - f - l, c - f + l};
}

// Local box point (u along heading, v to the left; both in [-1, 1] of the half extents).
Vec2 box_point(const OrientedBox& b, double u, double v) {
  const Vec2 f{b.cos_heading * 0.5 * b.length_m, b.sin_heading * 0.5 * b.length_m};
  const Vec2 l{-b.sin_heading * 0.5 * b.width_m, b.cos_heading * 0.5 * b.width_m};
  return b.center_m + u * f + v * l;
}

// A round number of metres close to a fifth of the frame width.
double scale_bar_length_m(double pixels_per_m, int width) {
  const double target = 0.2 * width / pixels_per_m;
  double best = 1.0;
  for (double base = 1e-2; base <= 1e5; base *= 10)
    for (double m : {1.0, 2.0, 5.0})
      if (std::abs(std::log(base * m / target)) < std::abs(std::log(best / target))) best = base * m;
  return best;
}

std::string format_metres(double m) {
  char buf[32];
  if (m >= 1.0) std::snprintf(buf, sizeof buf, "%.0f m", m);
  else std::snprintf(buf, sizeof buf, "%.2g m", m);
  return buf;
}

}  // namespace

void validate(const RenderOptions& o) {
  if (o.width < 16 || o.width > 8192) IMAPSIM_FAIL("render option width ", o.width, " outside [16, 8192]");
  if (o.height < 16 || o.height > 8192) IMAPSIM_FAIL("render option height ", o.height, " outside [16, 8192]");
  if (!(o.view_radius_m > 0.0) || !std::isfinite(o.view_radius_m))
    IMAPSIM_FAIL("render option view_radius_m ", o.view_radius_m, " must be positive and finite");
  if (o.msaa_samples < 0 || o.msaa_samples > 16)
    IMAPSIM_FAIL("render option msaa_samples ", o.msaa_samples, " outside [0, 16]");
}

ViewTransform view_for(const SceneDrawing& scene, const RenderOptions& o) {
  ViewTransform v;
  v.width = o.width;
  v.height = o.height;
  if (o.camera == CameraMode::kFollowEgo && scene.ego_position_m) {
    v.center_m = *scene.ego_position_m;
    v.pixels_per_m = 0.5 * std::min(o.width, o.height) / o.view_radius_m;
    if (o.rotate_with_ego) {
      const double rot = 0.5 * kPi - scene.ego_heading_rad;
      v.cos_rot = std::cos(rot);
      v.sin_rot = std::sin(rot);
    }
    return v;
  }
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  auto grow = [&](Vec2 p, double r) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
    x0 = std::min(x0, p.x - r), x1 = std::max(x1, p.x + r);
    y0 = std::min(y0, p.y - r), y1 = std::max(y1, p.y + r);
  };
  for (const auto& r : scene.roads)
    for (const Vec2& p : r.points_m) grow(p, 0.0);
  for (const auto& a : scene.agents) grow(a.box.center_m, 0.5 * std::hypot(a.box.length_m, a.box.width_m));
  if (!(x0 <= x1)) {  // nothing to frame
    v.pixels_per_m = 0.5 * std::min(o.width, o.height) / o.view_radius_m;
    return v;
  }
  v.center_m = {0.5 * (x0 + x1), 0.5 * (y0 + y1)};
  const double w = std::max(x1 - x0, 10.0) * 1.04, h = std::max(y1 - y0, 10.0) * 1.04;
  v.pixels_per_m = std::min(o.width / w, o.height / h);
  return v;
}

void build_frame_mesh(const SceneDrawing& scene, const RenderOptions& o, FrameMesh& mesh) {
  mesh.xy.clear();
  mesh.rgba.clear();
  const ViewTransform view = view_for(scene, o);
  MeshWriter out(mesh, o.width, o.height);
  // Widths are given for a 512-pixel frame and grow with the frame so 1080p looks the same.
  const double u = std::min(o.width, o.height) / 512.0;
  std::vector<Vec2> px;
  auto to_px = [&](const std::vector<Vec2>& world) {
    px.resize(world.size());
    for (std::size_t i = 0; i < world.size(); ++i) px[i] = view.to_pixel(world[i]);
  };

  // Road fills first, then lines in an order that keeps the important ones on top.
  for (const RoadDrawing& r : scene.roads) {
    Rgb fill;
    if (!road_fill(r.type, fill) || r.points_m.size() < 3) continue;
    to_px(r.points_m);
    if (out.visible(px, 0)) out.fan(px, rgba(fill));
  }
  for (RoadType type : {RoadType::kDriveway, RoadType::kLane, RoadType::kSpeedBump,
                        RoadType::kCrosswalk, RoadType::kRoadLine, RoadType::kRoadEdge}) {
    const LineStyle st = road_style(type);
    const bool closed = type == RoadType::kCrosswalk || type == RoadType::kSpeedBump;
    for (const RoadDrawing& r : scene.roads) {
      if (r.type != type) continue;
      to_px(r.points_m);
      if (!out.visible(px, 4 * u)) continue;
      if (!closed) simplify(px, 0.2);
      out.polyline(px, std::max(1.0, st.width_px * u), rgba(st.colour, st.alpha), closed && px.size() >= 3);
    }
  }
  // Stop signs: small octagons, at least a few pixels wide.
  const LineStyle stop = road_style(RoadType::kStopSign);
  for (const RoadDrawing& r : scene.roads) {
    if (r.type != RoadType::kStopSign || r.points_m.empty()) continue;
    const Vec2 c = view.to_pixel(r.points_m.front());
    const double rad = std::max(1.0 * view.pixels_per_m, 3.0 * u);
    std::vector<Vec2> oct;
    for (int k = 0; k < 8; ++k)
      oct.push_back(c + rad * Vec2{std::cos((k + 0.5) * kPi / 4), std::sin((k + 0.5) * kPi / 4)});
    if (!out.visible(oct, 0)) continue;
    out.fan(oct, rgba(stop.colour));
    out.polyline(oct, 1.0, rgba(stop.colour), true);  // soft edge
  }

  // Overlays: faint samples first so plans and predictions stay readable on top.
  auto colour_of_track = [&](std::optional<std::int64_t> id, Rgb fallback) {
    if (!id) return fallback;
    for (const AgentDrawing& a : scene.agents)
      if (a.track_id == *id) return agent_colour(a);
    return fallback;
  };
  for (OverlayKind kind : {OverlayKind::kCemSample, OverlayKind::kGroundTruth,
                           OverlayKind::kPrediction, OverlayKind::kEgoPlan}) {
    const LineStyle st = overlay_style(kind);
    for (const TrajectoryOverlay& t : scene.overlays) {
      if (t.kind != kind || t.points_m.size() < 2) continue;
      to_px(t.points_m);
      // Predictions and logged futures take their agent's colour (darkened for the log) so
      // that they read as that agent's and never as road markings.
      Rgb col = st.colour;
      if (kind == OverlayKind::kPrediction) col = colour_of_track(t.track_id, st.colour);
      if (kind == OverlayKind::kGroundTruth) col = mix(colour_of_track(t.track_id, st.colour), Rgb{0, 0, 0}, 0.25);
      if (st.dashed) out.dashed(px, st.width_px * u, rgba(col, st.alpha), 7 * u, 5 * u);
      else out.polyline(px, st.width_px * u, rgba(col, st.alpha));
      if (kind == OverlayKind::kEgoPlan || kind == OverlayKind::kPrediction) {
        // A dot at the end marks the horizon.
        const Vec2 e = px.back();
        const double rad = 0.9 * st.width_px * u + 1.0;
        std::vector<Vec2> dot;
        for (int k = 0; k < 8; ++k) dot.push_back(e + rad * Vec2{std::cos(k * kPi / 4), std::sin(k * kPi / 4)});
        out.fan(dot, rgba(col, st.alpha));
      }
    }
  }

  // Agents: box, darker outline, lighter heading triangle in the front part of the box
  // (the centre keeps the fill colour), collision/offroad rings.
  std::vector<Vec2> poly(4);
  for (const AgentDrawing& a : scene.agents) {
    const auto corners = box_corners(a.box);
    for (int k = 0; k < 4; ++k) poly[k] = view.to_pixel(corners[k]);
    if (!out.visible(poly, 4 * u)) continue;
    const Rgb fill = agent_colour(a);
    out.fan(poly, rgba(fill));
    const Vec2 tip = view.to_pixel(box_point(a.box, 0.92, 0.0));
    const Vec2 bl = view.to_pixel(box_point(a.box, 0.35, 0.62));
    const Vec2 br = view.to_pixel(box_point(a.box, 0.35, -0.62));
    out.triangle(tip, bl, br, rgba(mix(fill, Rgb{255, 255, 255}, 0.6)));
    out.polyline(poly, std::max(1.0, 1.2 * u), rgba(mix(fill, Rgb{0, 0, 0}, 0.45)), true);
    if (a.collided) out.polyline(poly, kCollidedRingPx * u, rgba(kCollidedRing), true);
    else if (a.offroad) out.polyline(poly, kOffroadRingPx * u, rgba(kOffroadRing), true);
  }

  // Traffic lights over the agents (render/style.h says why).
  const double light_extent = signal_marker_extent(view, u);
  const std::vector<Vec2> light_px = signal_marker_centres(scene.traffic_lights, view, light_extent);
  for (std::size_t i = 0; i < light_px.size(); ++i)
    if (std::isfinite(light_px[i].x) && std::isfinite(light_px[i].y))
      draw_signal_marker(out, light_px[i], light_extent, scene.traffic_lights[i].state, u);

  // Labels. Text sizes are whole multiples of the 5x7 font so glyphs stay crisp.
  const Rgba ink = rgba(Rgb{25, 25, 25});
  const Rgba paper = rgba(o.background, 0.8f);
  if (o.show_ids) {
    const int s = std::max(1, static_cast<int>(std::lround(1.5 * u)));
    for (const AgentDrawing& a : scene.agents) {
      const Vec2 c = view.to_pixel(a.box.center_m);
      const double r = 0.5 * std::hypot(a.box.length_m, a.box.width_m) * view.pixels_per_m;
      const std::string id = std::to_string(a.track_id);
      const double x = c.x + 0.7 * r + 1, y = c.y - 0.7 * r - font::kGlyphHeight * s - 1;
      if (x > o.width || y > o.height || x + font::text_width(id) * s < 0 || y + font::kGlyphHeight * s < 0) continue;
      out.rect(x - s, y - s, x + (font::text_width(id) + 1) * s, y + (font::kGlyphHeight + 1) * s, paper);
      out.text(id, x, y, s, ink);
    }
  }
  const int s = std::max(1, static_cast<int>(std::lround(2.5 * u)));
  const double margin = 8 * u;
  if (o.show_time) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "t = %.1f s", scene.time_s);
    const std::string t = buf;
    out.rect(margin - 2 * s, margin - 2 * s, margin + (font::text_width(t) + 2) * s,
             margin + (font::kGlyphHeight + 2) * s, paper);
    out.text(t, margin, margin, s, ink);
  }
  if (o.show_scale_bar) {
    const double len_m = scale_bar_length_m(view.pixels_per_m, o.width);
    const double len_px = len_m * view.pixels_per_m;
    const std::string label = format_metres(len_m);
    const double x0 = margin, y_bar = o.height - margin - 2 * u;
    const double y_text = y_bar - 4 * u - font::kGlyphHeight * s;
    out.rect(x0 - 2 * s, y_text - 2 * s, x0 + std::max(len_px, (font::text_width(label) + 0.0) * s) + 2 * s,
             y_bar + 2 * u + 2 * s, paper);
    out.rect(x0, y_bar - 1.5 * u, x0 + len_px, y_bar + 1.5 * u, ink);
    out.rect(x0, y_bar - 5 * u, x0 + 1.5 * u, y_bar + 1.5 * u, ink);
    out.rect(x0 + len_px - 1.5 * u, y_bar - 5 * u, x0 + len_px, y_bar + 1.5 * u, ink);
    out.text(label, x0, y_text, s, ink);
  }
  if (o.show_legend) draw_legend(layout_legend(legend_entries(scene, view), o.width, o.height), o, out);
}

}  // namespace imapsim
