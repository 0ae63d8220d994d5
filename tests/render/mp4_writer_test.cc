#include "render/mp4_writer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "env/core/error.h"
#include "render/osmesa_renderer.h"
#include "tests/render/test_scenes.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

RenderOptions small_frames() {
  RenderOptions o;
  o.width = 96;
  o.height = 64;
  o.view_radius_m = 20.0;
  return o;
}

// An agent driving across the frame: N different frames.
void write_episode(const std::filesystem::path& path, int n, const RenderOptions& o) {
  OsmesaRenderer renderer(o);
  Mp4Writer video(path, o.width, o.height, VideoOptions{});
  for (int i = 0; i < n; ++i) {
    SceneDrawing s = testing::one_agent_scene({-10.0 + i, 0.0}, 0.0, "imap");
    s.time_s = 0.1 * i;
    video.write(renderer.render(s));
  }
  EXPECT_EQ(video.frames_written(), n);
  video.close();
  video.close();  // harmless
}

TEST(Mp4Writer, ReadBackHasFrameCountSizeCodec) {
  const auto path = imapsim::testing::temp_dir() / "episode.mp4";
  write_episode(path, 17, small_frames());
  std::vector<RgbImage> frames;
  const VideoInfo info = probe_video(path, &frames);
  EXPECT_EQ(info.frame_count, 17);
  EXPECT_EQ(info.width, 96);
  EXPECT_EQ(info.height, 64);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_EQ(info.pixel_format, "yuv420p");
  EXPECT_NEAR(info.fps, 10.0, 1e-9);
  EXPECT_NEAR(info.duration_s, 1.7, 0.11);
  ASSERT_EQ(frames.size(), 17u);
  // The decoded last frame shows the agent (centre 6 m right of the frame centre at 1.6
  // px/m, rear half) in its colour; the codec is lossy, so loosely.
  const std::uint32_t p = frames.back().pixel(32, 55);
  EXPECT_NEAR(static_cast<int>((p >> 16) & 255), role_colour("imap").r, 30);
  EXPECT_NEAR(static_cast<int>(p & 255), role_colour("imap").b, 30);
}

TEST(Mp4Writer, SameEpisodeTwiceGivesIdenticalFiles) {
  const auto dir = imapsim::testing::temp_dir();
  write_episode(dir / "a.mp4", 8, small_frames());
  write_episode(dir / "b.mp4", 8, small_frames());
  EXPECT_EQ(imapsim::testing::read_file(dir / "a.mp4"), imapsim::testing::read_file(dir / "b.mp4"));
}

TEST(Mp4Writer, RejectsOddSizesWrongFramesAndBadOptions) {
  const auto dir = imapsim::testing::temp_dir();
  EXPECT_THROW(Mp4Writer(dir / "odd.mp4", 95, 64), Error);
  EXPECT_THROW(Mp4Writer(dir / "fps.mp4", 96, 64, VideoOptions{0.0}), Error);
  Mp4Writer w(dir / "ok.mp4", 96, 64);
  RgbImage wrong{64, 64, std::vector<std::uint8_t>(64 * 64 * 3)};
  EXPECT_THROW(w.write(wrong), Error);
  w.close();
  RgbImage right{96, 64, std::vector<std::uint8_t>(96 * 64 * 3)};
  EXPECT_THROW(w.write(right), Error);
  EXPECT_THROW(probe_video(dir / "missing.mp4"), Error);
}

TEST(Mp4Writer, NonIntegerFrameRate) {
  const auto path = imapsim::testing::temp_dir() / "ntsc.mp4";
  VideoOptions v;
  v.fps = 29.97;
  {
    Mp4Writer w(path, 32, 32, v);
    RgbImage img{32, 32, std::vector<std::uint8_t>(32 * 32 * 3, 128)};
    for (int i = 0; i < 5; ++i) w.write(img);
  }  // destructor finishes the file
  const VideoInfo info = probe_video(path);
  EXPECT_EQ(info.frame_count, 5);
  EXPECT_NEAR(info.fps, 29.97, 0.01);
}

}  // namespace
}  // namespace imapsim
