#include "render/signal_marker.h"

#include <algorithm>
#include <numbers>

namespace imapsim {

void draw_signal_marker(MeshWriter& out, Vec2 centre, double extent, SignalState state, double u) {
  const SignalStyle st = signal_style(state);
  const double outline = std::max(1.0, 1.2 * u);
  // A flashing light keeps its base colour inside and gets a halo ring at the rim.
  const double body = st.flashing ? 0.5 * extent : extent;
  std::vector<Vec2> shape;
  if (st.shape == SignalShape::kArrow) {
    // Pointing up (pixel y grows downwards); the centroid sits on the stop point.
    shape = regular_polygon(centre, body, 3, -0.5 * std::numbers::pi);
  } else {
    shape = regular_polygon(centre, body, 16);
  }
  if (!out.visible(shape, extent)) return;
  out.fan(shape, rgba(st.colour));
  out.polyline(shape, outline, rgba(kSignalHousing), true);
  if (st.flashing) {
    const double ring = std::max(1.0, 0.18 * extent);
    out.polyline(regular_polygon(centre, extent - 0.5 * ring, 16), ring, rgba(st.colour), true);
  }
}

double signal_marker_extent(const ViewTransform& view, double u) {
  return std::max(1.3 * view.pixels_per_m, 4.5 * u);
}

std::vector<Vec2> signal_marker_centres(const std::vector<TrafficLightDrawing>& lights, const ViewTransform& view,
                                        double extent) {
  std::vector<Vec2> stop_px, out;
  stop_px.reserve(lights.size());
  out.reserve(lights.size());
  for (const TrafficLightDrawing& l : lights) stop_px.push_back(view.to_pixel(l.stop_point_m));
  for (std::size_t i = 0; i < lights.size(); ++i) {
    // Slot = number of distinct other states shown at this point before this light's own.
    std::vector<SignalState> seen;
    for (std::size_t j = 0; j < i; ++j) {
      if (!((stop_px[j] - stop_px[i]).norm() <= 0.5 * extent)) continue;  // also skips NaN points
      if (std::find(seen.begin(), seen.end(), lights[j].state) != seen.end()) continue;
      seen.push_back(lights[j].state);
    }
    const auto own = std::find(seen.begin(), seen.end(), lights[i].state);
    const auto slot = static_cast<double>(own - seen.begin());  // seen.size() when new here
    out.push_back(stop_px[i] + Vec2{2.2 * extent * slot, 0.0});
  }
  return out;
}

}  // namespace imapsim
