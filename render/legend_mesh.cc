#include "render/legend_mesh.h"

#include <algorithm>
#include <cmath>

#include "render/signal_marker.h"

namespace imapsim {

namespace {

constexpr Rgb kInk{25, 25, 25};
constexpr Rgb kFrame{170, 170, 170};
constexpr Rgb kMarkedBoxFill{205, 205, 205};  // neutral, so the ring's colour is what reads

// A car-like box inside the swatch (as long as the swatch, half as high), outlined like the
// frame's boxes; returns its corners for a ring on top.
std::vector<Vec2> box_swatch(MeshWriter& out, const LegendRect& r, int s, Rgb fill, double u) {
  const double x0 = r.left + 2 * s, x1 = r.right - 2 * s, y0 = r.top + 0.5 * s, y1 = r.bottom - 0.5 * s;
  std::vector<Vec2> corners = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  out.rect(x0, y0, x1, y1, rgba(fill));
  out.polyline(corners, std::max(1.0, 1.2 * u), rgba(mix(fill, Rgb{0, 0, 0}, 0.45)), true);
  return corners;
}

void line_swatch(MeshWriter& out, const LegendRect& r, OverlayKind kind, double u) {
  const LineStyle st = overlay_style(kind);
  // CEM samples are faint in the frame because dozens overlap; a single one would vanish here.
  const Rgba colour = rgba(st.colour, std::max(st.alpha, 0.6f));
  const double w = std::min<double>(st.width_px * u, r.bottom - r.top);
  const bool horizon_dot = kind == OverlayKind::kEgoPlan || kind == OverlayKind::kPrediction;
  const double dot = 0.9 * w + 1.0;  // as in the frame; kept inside the swatch, off the label
  const double mid = 0.5 * (r.top + r.bottom), end = horizon_dot ? r.right - dot : r.right;
  const std::vector<Vec2> line = {{static_cast<double>(r.left), mid}, {end, mid}};
  if (st.dashed) out.dashed(line, w, colour, 7 * u, 5 * u);
  else out.polyline(line, w, colour);
  if (horizon_dot) out.fan(regular_polygon(line.back(), dot, 8), colour);
}

}  // namespace

void draw_legend(const LegendLayout& L, const RenderOptions& o, MeshWriter& out) {
  if (!L.visible) return;
  const double u = std::min(o.width, o.height) / 512.0;
  const int s = L.text_scale;
  const LegendRect& b = L.box;
  out.rect(b.left, b.top, b.right, b.bottom, rgba(o.background, 0.88f));
  out.polyline({{b.left + 0.5, b.top + 0.5}, {b.right - 0.5, b.top + 0.5}, {b.right - 0.5, b.bottom - 0.5},
                {b.left + 0.5, b.bottom - 0.5}},
               1.0, rgba(kFrame), true);
  for (const LegendRow& row : L.rows) {
    const LegendEntry& e = row.entry;
    const LegendRect& sw = row.swatch;
    switch (e.swatch) {
      case LegendSwatch::kAgent: box_swatch(out, sw, s, e.colour, u); break;
      case LegendSwatch::kAgentMark: {
        const bool collided = e.colour == kCollidedRing;
        // The frame's ring width, capped so the neutral box still shows inside it.
        const double ring = std::min((collided ? kCollidedRingPx : kOffroadRingPx) * u, 0.3 * (sw.bottom - sw.top));
        out.polyline(box_swatch(out, sw, s, kMarkedBoxFill, u), std::max(1.0, ring), rgba(e.colour), true);
        break;
      }
      case LegendSwatch::kOverlay: line_swatch(out, sw, e.overlay, u); break;
      case LegendSwatch::kTrafficLight:
        draw_signal_marker(out, {0.5 * (sw.left + sw.right), 0.5 * (sw.top + sw.bottom)}, 0.5 * (sw.bottom - sw.top) + 0.5 * s,
                           e.signal, u);
        break;
      case LegendSwatch::kNote: break;
    }
    out.text(e.label, row.text_col, row.text_row, s, rgba(kInk));
  }
}

}  // namespace imapsim
