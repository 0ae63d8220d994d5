#pragma once
// Headless top-down renderer: Mesa's software OpenGL (OSMesa, llvmpipe) draws a SceneDrawing
// into an off-screen buffer; no display or X server is needed. GL types stay in the .cc.
#include <memory>

#include "env/draw/frame_renderer.h"
#include "render/render_options.h"

namespace imapsim {

class OsmesaRenderer final : public FrameRenderer {
 public:
  // Creates the GL context and buffers. Throws Error for bad options or when OSMesa cannot
  // create a context.
  explicit OsmesaRenderer(RenderOptions options = {});
  ~OsmesaRenderer() override;
  OsmesaRenderer(const OsmesaRenderer&) = delete;
  OsmesaRenderer& operator=(const OsmesaRenderer&) = delete;

  // Draws one frame (opaque RGB, row 0 at the top). The same scene and options give the same
  // bytes on one machine.
  RgbImage render(const SceneDrawing& scene) override;
  int width() const override;
  int height() const override;
  const RenderOptions& options() const;
  // Samples per pixel actually in use (the driver may offer fewer than asked; 1 = none).
  int msaa_samples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imapsim
