#include "env/io/gzip.h"

#include <zlib.h>

#include <algorithm>
#include <climits>

#include "env/core/error.h"

namespace imapsim::io {

namespace {

// RAII for a z_stream set up for gzip-only decoding (windowBits 15 + 16).
class Inflater {
 public:
  Inflater() {
    ok_ = inflateInit2(&zs_, 16 + MAX_WBITS) == Z_OK;
  }
  ~Inflater() {
    if (ok_) inflateEnd(&zs_);
  }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;
  bool ok() const { return ok_; }
  z_stream& zs() { return zs_; }

 private:
  z_stream zs_{};
  bool ok_ = false;
};

std::string zlib_message(const z_stream& zs, int code) {
  if (zs.msg) return zs.msg;
  return "zlib error " + std::to_string(code);
}

}  // namespace

bool is_gzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

std::string gunzip(std::string_view compressed, const std::string& source, std::size_t max_output) {
  if (compressed.size() > UINT_MAX)
    IMAPSIM_FAIL(source, ": gzip input of ", compressed.size(), " bytes is too large");
  Inflater inflater;
  if (!inflater.ok()) IMAPSIM_FAIL(source, ": cannot initialise zlib");
  z_stream& zs = inflater.zs();
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  zs.avail_in = static_cast<uInt>(compressed.size());

  std::string out;
  // Scenes compress about 6x; start there and double, never past max_output + 1 (one byte more
  // than allowed is how an oversized stream is detected).
  std::size_t capacity = std::min(max_output + 1, std::max<std::size_t>(compressed.size() * 8, 1 << 16));
  out.resize(capacity);
  std::size_t produced = 0;
  while (true) {
    if (produced == capacity) {
      if (capacity > max_output)
        IMAPSIM_FAIL(source, ": gzip data decompresses to more than ", max_output,
                     " bytes (corrupt file or zip bomb?)");
      capacity = std::min(max_output + 1, capacity * 2);
      out.resize(capacity);
    }
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    zs.avail_out = static_cast<uInt>(std::min<std::size_t>(capacity - produced, UINT_MAX));
    const uInt before = zs.avail_out;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    produced += before - zs.avail_out;
    if (produced > max_output)
      IMAPSIM_FAIL(source, ": gzip data decompresses to more than ", max_output,
                   " bytes (corrupt file or zip bomb?)");
    if (rc == Z_STREAM_END) {
      if (zs.avail_in == 0) break;
      // Another gzip member may follow (what `cat a.gz b.gz` makes); anything else is garbage.
      const std::string_view rest(reinterpret_cast<const char*>(zs.next_in), zs.avail_in);
      if (!is_gzip(rest))
        IMAPSIM_FAIL(source, ": ", rest.size(), " bytes of trailing garbage after the gzip stream");
      if (inflateReset(&zs) != Z_OK) IMAPSIM_FAIL(source, ": corrupt gzip data: ", zlib_message(zs, rc));
      continue;
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && zs.avail_in == 0)
      IMAPSIM_FAIL(source, ": truncated gzip data (stream ends after ", compressed.size(), " bytes)");
    if (rc == Z_BUF_ERROR && zs.avail_out == 0) continue;  // only needed more output room
    IMAPSIM_FAIL(source, ": corrupt gzip data: ", zlib_message(zs, rc));
  }
  out.resize(produced);
  return out;
}

std::string gunzip_prefix(std::string_view compressed, std::size_t max_output) {
  Inflater inflater;
  if (!inflater.ok() || compressed.size() > UINT_MAX) return {};
  z_stream& zs = inflater.zs();
  std::string out(max_output, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  zs.avail_in = static_cast<uInt>(compressed.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(max_output);
  const int rc = inflate(&zs, Z_SYNC_FLUSH);
  if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) return {};
  out.resize(max_output - zs.avail_out);
  return out;
}

}  // namespace imapsim::io
