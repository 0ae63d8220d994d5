#pragma once
// Where an episode's frames go: an MP4 video, a folder of per-step PNGs, or both. Used by
// `imapsim run --video/--frames`; checks and creates the outputs up front so a run never
// fails at its end for a path that already exists.
#include <filesystem>
#include <memory>
#include <optional>

#include "env/draw/frame_renderer.h"
#include "render/mp4_writer.h"

namespace imapsim {

struct FrameOutputOptions {
  std::optional<std::filesystem::path> video;       // .mp4 file
  std::optional<std::filesystem::path> frames_dir;  // frame_000000.png, frame_000001.png, ...
  bool force = false;                               // overwrite existing outputs
  VideoOptions video_options;                       // set fps = 1 / dt_s
};

class FrameOutputs {
 public:
  // Applies the overwrite guard to every output and opens the video. Throws Error naming the
  // path when an output exists without force, or the video cannot be opened.
  FrameOutputs(const FrameOutputOptions& options, int width, int height);
  ~FrameOutputs();
  // True when at least one output was asked for (otherwise write() does nothing).
  bool active() const;
  // Appends one frame to every output.
  void write(const RgbImage& frame);
  // Finishes the video; a second call does nothing.
  void close();
  int frames_written() const { return frames_; }

 private:
  FrameOutputOptions options_;
  std::unique_ptr<Mp4Writer> video_;
  int frames_ = 0;
};

}  // namespace imapsim
