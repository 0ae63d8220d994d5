#include "render/output_path.h"

#include <gtest/gtest.h>

#include "env/core/error.h"
#include "render/frame_outputs.h"
#include "render/png_io.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

namespace fs = std::filesystem;

TEST(OutputPath, RefusesToOverwriteUnlessForced) {
  const auto dir = imapsim::testing::temp_dir();
  const auto file = imapsim::testing::write_file(dir / "out.png", "old");
  try {
    prepare_output_file(file, false);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("out.png"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos);
  }
  EXPECT_NO_THROW(prepare_output_file(file, true));
  EXPECT_EQ(imapsim::testing::read_file(file), "old") << "the guard itself deletes nothing";
  EXPECT_THROW(prepare_output_file(dir, true), Error) << "a folder is not a file path";
}

TEST(OutputPath, CreatesMissingFolders) {
  const auto dir = imapsim::testing::temp_dir();
  prepare_output_file(dir / "a" / "b" / "c.mp4", false);
  EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
  prepare_output_dir(dir / "frames" / "x", false);
  EXPECT_TRUE(fs::is_directory(dir / "frames" / "x"));
  EXPECT_NO_THROW(prepare_output_dir(dir / "frames" / "x", false)) << "an empty folder is fine";
  imapsim::testing::write_file(dir / "frames" / "x" / "old.png", "x");
  EXPECT_THROW(prepare_output_dir(dir / "frames" / "x", false), Error);
  EXPECT_NO_THROW(prepare_output_dir(dir / "frames" / "x", true));
  EXPECT_THROW(prepare_output_dir(dir / "frames" / "x" / "old.png", true), Error);
}

TEST(OutputPath, FrameFilesSortInStepOrder) {
  EXPECT_EQ(frame_file("d", 42), fs::path("d") / "frame_000042.png");
  EXPECT_LT(frame_file("d", 9).string(), frame_file("d", 10).string());
}

TEST(FrameOutputs, WritesVideoAndFramesAndGuardsBoth) {
  const auto dir = imapsim::testing::temp_dir();
  FrameOutputOptions o;
  o.video = dir / "v" / "run.mp4";
  o.frames_dir = dir / "frames";
  {
    FrameOutputs out(o, 32, 32);
    EXPECT_TRUE(out.active());
    RgbImage img{32, 32, std::vector<std::uint8_t>(32 * 32 * 3, 200)};
    for (int i = 0; i < 3; ++i) out.write(img);
    out.close();
    EXPECT_EQ(out.frames_written(), 3);
  }
  EXPECT_EQ(probe_video(*o.video).frame_count, 3);
  EXPECT_EQ(read_png(frame_file(*o.frames_dir, 2)).width, 32);
  EXPECT_THROW(FrameOutputs(o, 32, 32), Error) << "both outputs exist now";
  o.force = true;
  EXPECT_NO_THROW(FrameOutputs(o, 32, 32));
  EXPECT_FALSE(FrameOutputs(FrameOutputOptions{}, 32, 32).active());
}

}  // namespace
}  // namespace imapsim
