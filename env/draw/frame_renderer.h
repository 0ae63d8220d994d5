#pragma once
// The drawing interface between the engine and a renderer (Box2D's b2DebugDraw pattern): env/
// hands a SceneDrawing to a FrameRenderer and gets pixels back, without knowing GL.
#include <cstdint>
#include <vector>

#include "env/draw/scene_drawing.h"

namespace imapsim {

// An 8-bit RGB image, rows top to bottom: pixel (row, col) channel c is
// rgb[(row * width + col) * 3 + c]. Layout H x W x 3 as Gymnasium's rgb_array.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  // The (r, g, b) of pixel (row, col); contract error when outside the image.
  std::uint32_t pixel(int row, int col) const;  // 0x00RRGGBB
  friend bool operator==(const RgbImage&, const RgbImage&) = default;
};

class FrameRenderer {
 public:
  virtual ~FrameRenderer() = default;
  // Draws one frame; the image has the renderer's configured size.
  virtual RgbImage render(const SceneDrawing& scene) = 0;
  // Pixel size of the frames render() returns.
  virtual int width() const = 0;
  virtual int height() const = 0;
};

}  // namespace imapsim
