#include "render/png_io.h"

#include <png.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "env/core/error.h"

namespace imapsim {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// libpng reports errors through longjmp; copy the message out and jump back, then throw from
// plain C++ code where unwinding is safe.
struct ErrorBox {
  char message[256] = {};
};
void on_png_error(png_structp png, png_const_charp msg) {
  auto* box = static_cast<ErrorBox*>(png_get_error_ptr(png));
  std::snprintf(box->message, sizeof box->message, "%s", msg);
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

// Returns false (message in box) when libpng failed. No C++ object with a destructor lives
// in this frame across setjmp.
bool write_rows(std::FILE* f, const RgbImage& img, png_bytep* rows, ErrorBox& box) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &box, on_png_error, on_png_warning);
  if (!png) return std::snprintf(box.message, sizeof box.message, "out of memory"), false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, f);
  // Level 3 compresses nearly as well as the default and is about twice as fast for frames.
  png_set_compression_level(png, 3);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width), static_cast<png_uint_32>(img.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}


bool read_rows(std::FILE* f, RgbImage& img, ErrorBox& box) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &box, on_png_error, on_png_warning);
  if (!png) return std::snprintf(box.message, sizeof box.message, "out of memory"), false;
  png_infop info = png_create_info_struct(png);
  // volatile: assigned after setjmp and read after a longjmp.
  png_bytep* volatile rows = nullptr;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_free(png, const_cast<png_bytep*>(rows));
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_gray_to_rgb(png);
  png_read_update_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (w == 0 || h == 0 || w > 16384 || h > 16384 || png_get_rowbytes(png, info) != w * 3)
    png_error(png, "unsupported image size or layout");
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  rows = static_cast<png_bytep*>(png_malloc(png, sizeof(png_bytep) * h));
  for (png_uint_32 r = 0; r < h; ++r) rows[r] = img.rgb.data() + static_cast<std::size_t>(r) * w * 3;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  png_free(png, const_cast<png_bytep*>(rows));
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

void write_png(const std::filesystem::path& path, const RgbImage& img) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != static_cast<std::size_t>(img.width) * img.height * 3)
    IMAPSIM_FAIL(path.string(), ": cannot write a PNG of a ", img.width, "x", img.height, " image holding ",
                 img.rgb.size(), " bytes");
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) IMAPSIM_FAIL(path.string(), ": cannot open for writing: ", std::strerror(errno));
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.height));
  for (int r = 0; r < img.height; ++r)
    rows[r] = const_cast<png_bytep>(img.rgb.data() + static_cast<std::size_t>(r) * img.width * 3);
  ErrorBox box;
  if (!write_rows(f.get(), img, rows.data(), box)) IMAPSIM_FAIL(path.string(), ": PNG write failed: ", box.message);
  if (std::fflush(f.get()) != 0 || std::ferror(f.get()))
    IMAPSIM_FAIL(path.string(), ": PNG write failed: ", std::strerror(errno));
}

RgbImage read_png(const std::filesystem::path& path) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) IMAPSIM_FAIL(path.string(), ": cannot open: ", std::strerror(errno));
  unsigned char sig[8] = {};
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
    IMAPSIM_FAIL(path.string(), ": not a PNG file (bad signature)");
  std::rewind(f.get());
  RgbImage img;
  ErrorBox box;
  if (!read_rows(f.get(), img, box)) IMAPSIM_FAIL(path.string(), ": PNG read failed: ", box.message);
  return img;
}

}  // namespace imapsim
