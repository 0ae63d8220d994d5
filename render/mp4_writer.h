#pragma once
// H.264 MP4 video of RgbImage frames (libavcodec/libavformat/libswscale, libx264 encoder,
// yuv420p: plays in browsers and ffprobe). FFmpeg types stay in the .cc.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "env/draw/frame_renderer.h"

namespace imapsim {

struct VideoOptions {
  double fps = 10.0;               // frames per second; use the simulation rate 1 / dt_s
  int crf = 23;                    // x264 constant rate factor: 0 lossless .. 51 worst
  // x264 preset (ultrafast .. veryslow). superfast: no macroblock-tree rate control, which
  // (in "veryfast" and up) gave different bytes run to run for some tiny videos here.
  std::string preset = "superfast";
  int threads = 1;                 // encoder threads; 1 gives bit-identical files run to run
};

class Mp4Writer {
 public:
  // Opens `path` (overwriting it: check with prepare_output_file first) for frames of
  // width x height. Throws Error naming the path for odd sizes (yuv420p needs even ones), a
  // bad fps/crf, or when FFmpeg cannot open the encoder or file.
  Mp4Writer(const std::filesystem::path& path, int width, int height, VideoOptions options = {});
  // Finishes the file when close() was not called; errors there are swallowed (call close()
  // to see them).
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  // Encodes one frame; pts = number of frames written before it. Throws Error when the image
  // size differs from the writer's or after close().
  void write(const RgbImage& frame);
  // Flushes the encoder and writes the trailer. A second call does nothing.
  void close();
  int frames_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What a video file holds, as libavformat/libavcodec read it back (every frame decoded).
struct VideoInfo {
  int width = 0;
  int height = 0;
  std::int64_t frame_count = 0;  // decoded frames
  std::string codec;             // e.g. "h264"
  std::string pixel_format;      // e.g. "yuv420p"
  double fps = 0.0;              // the stream's average frame rate
  double duration_s = 0.0;
};

// Reads `path` back; when `frames` is given, fills it with every decoded frame as RGB.
// Throws Error naming the path when it is missing or has no video stream.
VideoInfo probe_video(const std::filesystem::path& path, std::vector<RgbImage>* frames = nullptr);

}  // namespace imapsim
