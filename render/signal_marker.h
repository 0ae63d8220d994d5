#pragma once
// How one traffic-light state is drawn (shape and colours in render/style.h), shared by the
// frame and its legend so the legend's sample is exactly what the frame shows.
#include <vector>

#include "env/core/geometry.h"
#include "env/draw/scene_drawing.h"
#include "render/mesh_writer.h"
#include "render/render_options.h"

namespace imapsim {

// The marker of `state` centred at `centre` (pixels), fitting inside a circle of `extent`
// pixels; u is the frame's width scale (1 at 512 pixels) for the outline widths.
void draw_signal_marker(MeshWriter& out, Vec2 centre, double extent, SignalState state, double u);

// Radius in pixels of a light's marker in the frame: about a third of a lane across, never
// smaller than a few pixels in zoomed-out views.
double signal_marker_extent(const ViewTransform& view, double u);

// Where each light's marker goes (pixels, one per light, in order). WOMD gives several lanes
// the same stop point; lights there that show different states are set side by side (to the
// right, one marker apart) so none hides another, while equal ones simply overlap.
std::vector<Vec2> signal_marker_centres(const std::vector<TrafficLightDrawing>& lights, const ViewTransform& view,
                                        double extent);

}  // namespace imapsim
