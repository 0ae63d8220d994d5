#pragma once
// Draws a laid-out legend (render/legend.h) as triangles on top of a frame.
#include "render/legend.h"
#include "render/mesh_writer.h"

namespace imapsim {

// A framed box on a translucent background, per row the swatch drawn the way the frame draws
// that thing (same colours, line styles and markers), then the label. Nothing when the layout
// is not visible.
void draw_legend(const LegendLayout& layout, const RenderOptions& options, MeshWriter& out);

}  // namespace imapsim
