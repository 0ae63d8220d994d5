#pragma once
// PNG files of RgbImage frames (libpng; its types stay in the .cc).
#include <filesystem>

#include "env/draw/frame_renderer.h"

namespace imapsim {

// Writes an 8-bit RGB PNG. Does not check for an existing file (see output_path.h). Throws
// Error naming the path when the file cannot be written or the image is malformed.
void write_png(const std::filesystem::path& path, const RgbImage& image);

// Reads any PNG libpng understands as 8-bit RGB (alpha dropped, grey expanded, 16-bit
// reduced). Throws Error naming the path when it is missing or not a PNG.
RgbImage read_png(const std::filesystem::path& path);

}  // namespace imapsim
