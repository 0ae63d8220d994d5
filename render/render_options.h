#pragma once
// Options of a top-down frame and the world-to-pixel transform they imply.
#include "env/core/geometry.h"
#include "env/draw/scene_drawing.h"
#include "render/style.h"

namespace imapsim {

enum class CameraMode {
  kFollowEgo,   // centred on the ego (falls back to kWholeScene when the frame has no ego)
  kWholeScene,  // fits every road point and agent
};

struct RenderOptions {
  int width = 512;   // pixels, 16..8192
  int height = 512;
  CameraMode camera = CameraMode::kFollowEgo;
  double view_radius_m = 40.0;   // follow-ego: metres from the centre to the nearer frame edge
  bool rotate_with_ego = false;  // follow-ego: the ego's heading points up instead of north up
  bool show_ids = false;         // agent track ids beside their boxes
  bool show_time = true;         // "t = 1.2 s" at the top left
  bool show_scale_bar = true;    // bottom left
  // Top right: one row per agent role, overlay kind, traffic-light state and collided /
  // offroad ring the frame shows (render/legend.h). On for stills and videos alike.
  bool show_legend = true;
  // Lines are anti-aliased by feathering (render/frame_mesh.cc) in any case; multisampling
  // also smooths box and triangle edges but costs about 3x the render time (llvmpipe offers
  // 4 samples). 0 or 1: off. Stills (imapsim render) use 4, videos 0.
  int msaa_samples = 0;
  Rgb background = kDefaultBackground;
};

// Throws Error naming the field and value when an option is out of range.
void validate(const RenderOptions& options);

// World (metres, y up) to pixel (column, row as floats, row 0 at the top; pixel (c, r) covers
// [c, c+1) x [r, r+1)).
struct ViewTransform {
  Vec2 center_m;
  double pixels_per_m = 1.0;
  double cos_rot = 1.0, sin_rot = 0.0;  // rotation applied to world offsets before scaling
  int width = 0, height = 0;

  Vec2 to_pixel(Vec2 world_m) const {
    const Vec2 d = world_m - center_m;
    const double vx = cos_rot * d.x - sin_rot * d.y, vy = sin_rot * d.x + cos_rot * d.y;
    return {0.5 * width + vx * pixels_per_m, 0.5 * height - vy * pixels_per_m};
  }
};

// The camera of `scene` under `options` (see CameraMode).
ViewTransform view_for(const SceneDrawing& scene, const RenderOptions& options);

}  // namespace imapsim
