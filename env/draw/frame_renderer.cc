#include "env/draw/frame_renderer.h"

#include "env/core/error.h"

namespace imapsim {

std::uint32_t RgbImage::pixel(int row, int col) const {
  IMAPSIM_CHECK(row >= 0 && row < height && col >= 0 && col < width, "pixel (", row, ", ", col,
                ") outside ", width, "x", height);
  const std::size_t i = (static_cast<std::size_t>(row) * width + col) * 3;
  return (std::uint32_t{rgb[i]} << 16) | (std::uint32_t{rgb[i + 1]} << 8) | rgb[i + 2];
}

}  // namespace imapsim
