#include "env/io/womd_tfrecord/tfrecord_reader.h"

#include <cstring>
#include <fstream>
#include <sstream>

#include "env/core/error.h"
#include "env/io/womd_tfrecord/crc32c.h"

namespace imapsim {

namespace {
constexpr std::uint64_t kHeaderBytes = 12;  // length + length CRC
constexpr std::uint64_t kFooterBytes = 4;   // data CRC

std::uint64_t load_u64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
std::uint32_t load_u32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
void store_u64(char* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}
void store_u32(char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}
}  // namespace

TfRecordReader::TfRecordReader(const std::string& path, TfRecordReaderOptions options)
    : name_(path), options_(options) {
  auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*file) IMAPSIM_FAIL(path, ": cannot open TFRecord file");
  file->seekg(0, std::ios::end);
  const auto end = file->tellg();
  if (end < 0) IMAPSIM_FAIL(path, ": cannot determine the file size");
  size_ = static_cast<std::uint64_t>(end);
  file->seekg(0, std::ios::beg);
  in_ = std::move(file);
}

TfRecordReader TfRecordReader::from_bytes(std::string name, std::string bytes,
                                          TfRecordReaderOptions options) {
  TfRecordReader r;
  r.name_ = std::move(name);
  r.options_ = options;
  r.size_ = bytes.size();
  r.in_ = std::make_unique<std::istringstream>(std::move(bytes), std::ios::binary);
  return r;
}

TfRecordReader::~TfRecordReader() = default;
TfRecordReader::TfRecordReader(TfRecordReader&&) noexcept = default;
TfRecordReader& TfRecordReader::operator=(TfRecordReader&&) noexcept = default;

std::string TfRecordReader::where() const {
  return detail::concat(name_, " record ", index_, " at byte ", offset_);
}

void TfRecordReader::fail(std::uint64_t offset, const std::string& what) const {
  IMAPSIM_FAIL(name_, " record ", next_index_, " at byte ", offset, ": ", what);
}

void TfRecordReader::record_problem(std::uint64_t offset, const std::string& what) {
  skipped_.push_back({next_index_, offset,
                      detail::concat(name_, " record ", next_index_, " at byte ", offset, ": ",
                                     what, " (skipped)")});
}

void TfRecordReader::reject_last(const std::string& what) {
  const std::string message = detail::concat(where(), ": ", what);
  if (!options_.skip_corrupt) throw Error(message);
  skipped_.push_back({index_, offset_, message + " (skipped)"});
}

bool TfRecordReader::seek_past(std::uint64_t length) {
  in_->seekg(static_cast<std::streamoff>(length + kFooterBytes), std::ios::cur);
  return static_cast<bool>(*in_);
}

// Reads and checks a header at next_offset_. kSkipped: an oversized record was skipped (the
// stream is already past it, the caller should try the next one).
TfRecordReader::Header TfRecordReader::read_header(std::uint64_t& length) {
  const std::uint64_t at = next_offset_;
  if (at == size_) return Header::kEnd;
  unsigned char header[kHeaderBytes];
  in_->read(reinterpret_cast<char*>(header), kHeaderBytes);
  const auto got = static_cast<std::uint64_t>(in_->gcount());
  if (got != kHeaderBytes)
    fail(at, detail::concat("truncated record header: ", got, " of ", kHeaderBytes,
                            " bytes before the end of the file"));
  length = load_u64(header);
  const std::uint32_t stored = load_u32(header + 8);
  const std::uint32_t actual = mask_crc32c(crc32c(header, 8));
  if (stored != actual)
    fail(at, detail::concat("length CRC mismatch (stored 0x", std::hex, stored, ", computed 0x",
                            actual, std::dec, ", length field ", length,
                            "): the file is corrupt from here on"));
  const std::uint64_t remaining = size_ - at - kHeaderBytes;
  // Truncation is checked first: no later record can be reached past it, so it is never skipped.
  if (length > remaining || remaining - length < kFooterBytes)
    fail(at, detail::concat("truncated record: length ", length, " needs ", length + kFooterBytes,
                            " bytes after the header but the file has ", remaining));
  if (length > options_.max_record_bytes) {
    const std::string what = detail::concat("record length ", length,
                                            " exceeds the maximum record size ",
                                            options_.max_record_bytes);
    if (!options_.skip_corrupt) fail(at, what);
    record_problem(at, what);
    if (!seek_past(length)) fail(at, "cannot seek past the oversized record");
    next_offset_ = at + kHeaderBytes + length + kFooterBytes;
    ++next_index_;
    return Header::kSkipped;
  }
  return Header::kOk;
}

bool TfRecordReader::next(std::string& data) {
  for (;;) {
    const std::uint64_t at = next_offset_;
    std::uint64_t length = 0;
    const Header h = read_header(length);
    if (h == Header::kEnd) return false;
    if (h == Header::kSkipped) continue;
    data.resize(length);
    in_->read(data.data(), static_cast<std::streamsize>(length));
    unsigned char footer[kFooterBytes];
    in_->read(reinterpret_cast<char*>(footer), kFooterBytes);
    if (!*in_) fail(at, "read error (file changed while reading?)");
    const std::uint32_t stored = load_u32(footer);
    const std::uint32_t actual = mask_crc32c(crc32c(data.data(), data.size()));
    next_offset_ = at + kHeaderBytes + length + kFooterBytes;
    if (stored != actual) {
      const std::string what = detail::concat("data CRC mismatch (stored 0x", std::hex, stored,
                                              ", computed 0x", actual, std::dec, ", length ",
                                              length, ")");
      if (!options_.skip_corrupt) fail(at, what);
      record_problem(at, what);
      ++next_index_;
      continue;
    }
    index_ = next_index_++;
    offset_ = at;
    return true;
  }
}

bool TfRecordReader::skip() {
  for (;;) {
    const std::uint64_t at = next_offset_;
    std::uint64_t length = 0;
    const Header h = read_header(length);
    if (h == Header::kEnd) return false;
    if (h == Header::kSkipped) continue;
    if (!seek_past(length)) fail(at, "cannot seek past the record");
    next_offset_ = at + kHeaderBytes + length + kFooterBytes;
    index_ = next_index_++;
    offset_ = at;
    return true;
  }
}

std::string frame_tfrecord(std::string_view data) {
  std::string out(kHeaderBytes + data.size() + kFooterBytes, '\0');
  store_u64(out.data(), data.size());
  store_u32(out.data() + 8, mask_crc32c(crc32c(out.data(), 8)));
  std::memcpy(out.data() + kHeaderBytes, data.data(), data.size());
  store_u32(out.data() + kHeaderBytes + data.size(), mask_crc32c(crc32c(data)));
  return out;
}

}  // namespace imapsim
