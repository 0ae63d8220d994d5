#pragma once
// Read-only access to one zarr v2 array of numpy structured records, as l5kit writes them:
// 1-D, C order, chunk files named "0", "1", ..., compressed with blosc (or uncompressed).
// Hand-written because Debian ships no C++ zarr library; the format subset is small (.zarray
// JSON + whole-chunk blosc decompression).
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace imapsim {

// One field of a structured dtype, e.g. ["extent", "<f4", [3]].
struct ZarrField {
  std::string name;
  char kind = 'f';            // numpy kind: 'f' float, 'i' signed, 'u' unsigned, 'b' bool,
                              // 'U' UCS-4 text, 'S' bytes, 'V' opaque
  int item_bytes = 0;         // bytes per element (U16: 64)
  bool big_endian = false;
  std::vector<std::int64_t> shape;  // sub-array shape; empty for a scalar
  std::size_t offset = 0;     // from the start of the record
  std::size_t count() const;  // elements (product of shape, 1 for a scalar)
};

struct ZarrDtype {
  std::vector<ZarrField> fields;  // a plain dtype ("<f8") is one field named ""
  std::size_t record_bytes = 0;
  // The field called `name`, or nullptr.
  const ZarrField* find(std::string_view name) const;
};

// Parses a .zarray "dtype" value given as JSON text (a string or a list of [name, type(,
// shape)]). Throws Error naming `where` and the offending type string.
ZarrDtype parse_zarr_dtype(std::string_view dtype_json, const std::string& where);

class ZarrArray {
 public:
  // Reads DIR/.zarray. Throws Error naming the file when it is missing or uses something this
  // reader does not support (zarr_format != 2, >1-D, filters, compressors other than blosc).
  explicit ZarrArray(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  std::int64_t size() const { return size_; }
  std::int64_t chunk_records() const { return chunk_records_; }
  const ZarrDtype& dtype() const { return dtype_; }
  // The field called `name`; throws Error naming the array when it has none, or when it is
  // not numeric or has fewer than `min_count` elements.
  const ZarrField& field(std::string_view name, std::size_t min_count = 1) const;

  // Bytes of record i (0 <= i < size()). Decompresses its chunk on first use and keeps the most
  // recent chunk, so a sequential pass decompresses each chunk once. The pointer is valid until
  // the next call. Throws Error naming the chunk file when it is missing or corrupt.
  const unsigned char* record(std::int64_t i);

  // Element k of a numeric field of a record, converted to double / int64.
  static double number(const unsigned char* rec, const ZarrField& f, std::size_t k = 0);
  static std::int64_t integer(const unsigned char* rec, const ZarrField& f, std::size_t k = 0);

  // Chunks decompressed so far (to check that each is read once).
  std::int64_t chunks_loaded() const { return chunks_loaded_; }
  std::uint64_t compressed_bytes_read() const { return compressed_bytes_read_; }

 private:
  void load_chunk(std::int64_t c);

  std::filesystem::path dir_;
  ZarrDtype dtype_;
  std::int64_t size_ = 0;
  std::int64_t chunk_records_ = 0;
  bool blosc_ = false;
  std::int64_t cached_chunk_ = -1;
  std::vector<unsigned char> chunk_;
  std::int64_t chunks_loaded_ = 0;
  std::uint64_t compressed_bytes_read_ = 0;
};

}  // namespace imapsim
