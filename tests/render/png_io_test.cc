#include "render/png_io.h"

#include <gtest/gtest.h>

#include "env/core/error.h"
#include "tests/support/test_data.h"

namespace imapsim {
namespace {

RgbImage gradient(int w, int h) {
  RgbImage img{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const std::size_t i = (static_cast<std::size_t>(r) * w + c) * 3;
      img.rgb[i] = static_cast<std::uint8_t>(c * 7);
      img.rgb[i + 1] = static_cast<std::uint8_t>(r * 5);
      img.rgb[i + 2] = static_cast<std::uint8_t>((r * c) & 255);
    }
  return img;
}

TEST(PngIo, RoundTripIsExact) {
  const auto path = imapsim::testing::temp_dir() / "g.png";
  const RgbImage img = gradient(37, 21);  // odd sizes: no row padding assumptions
  write_png(path, img);
  const RgbImage back = read_png(path);
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 21);
  EXPECT_TRUE(back == img);
  EXPECT_EQ(back.pixel(0, 1) >> 16, 7u) << "row 0 is the top row";
}

TEST(PngIo, ErrorsNameThePath) {
  const auto dir = imapsim::testing::temp_dir();
  const auto not_png = imapsim::testing::write_file(dir / "x.png", "definitely not a png file");
  try {
    read_png(not_png);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_png(dir / "missing.png"), Error);
  EXPECT_THROW(write_png(dir / "no_such_folder" / "a.png", gradient(4, 4)), Error);
  RgbImage bad{4, 4, std::vector<std::uint8_t>(5)};
  EXPECT_THROW(write_png(dir / "bad.png", bad), Error);
}

}  // namespace
}  // namespace imapsim
