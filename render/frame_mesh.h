#pragma once
// Turns a SceneDrawing into coloured triangles in pixel space, on the CPU. Every line becomes
// a strip of its exact pixel width (mitred joins, dashes cut here), so the GL side only fills
// triangles: the picture does not depend on a driver's wide-line or line-smoothing support.
#include <cstdint>
#include <vector>

#include "env/draw/scene_drawing.h"
#include "render/render_options.h"

namespace imapsim {

struct FrameMesh {
  std::vector<float> xy;           // 2 floats per vertex, pixels (x right, y down)
  std::vector<std::uint8_t> rgba;  // 4 bytes per vertex
  std::size_t vertex_count() const { return xy.size() / 2; }
};

// Triangles in drawing order (painter's algorithm): road fills, road lines by type (lanes
// under road lines under edges), overlays, agents (ego last), traffic lights, labels, the
// legend (render/legend.h). Geometry entirely
// outside the frame is skipped. `mesh` is cleared first; its capacity is reused.
void build_frame_mesh(const SceneDrawing& scene, const RenderOptions& options, FrameMesh& mesh);

}  // namespace imapsim
