#include "render/frame_outputs.h"

#include "render/output_path.h"
#include "render/png_io.h"

namespace imapsim {

FrameOutputs::FrameOutputs(const FrameOutputOptions& options, int width, int height) : options_(options) {
  if (options_.video) prepare_output_file(*options_.video, options_.force);
  if (options_.frames_dir) prepare_output_dir(*options_.frames_dir, options_.force);
  if (options_.video) video_ = std::make_unique<Mp4Writer>(*options_.video, width, height, options_.video_options);
}

FrameOutputs::~FrameOutputs() = default;

bool FrameOutputs::active() const { return options_.video || options_.frames_dir; }

void FrameOutputs::write(const RgbImage& frame) {
  if (video_) video_->write(frame);
  if (options_.frames_dir) write_png(frame_file(*options_.frames_dir, frames_), frame);
  ++frames_;
}

void FrameOutputs::close() {
  if (video_) video_->close();
}

}  // namespace imapsim
