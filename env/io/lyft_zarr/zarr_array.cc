// The only file that sees nlohmann-json and blosc for the zarr reader.
#include "env/io/lyft_zarr/zarr_array.h"

#include <blosc.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "env/core/error.h"

namespace imapsim {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_all(const fs::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) IMAPSIM_FAIL(path.string(), ": cannot open ", what);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) IMAPSIM_FAIL(path.string(), ": read error");
  return bytes;
}

ZarrField parse_type(const std::string& name, const std::string& type, const std::string& where) {
  ZarrField f;
  f.name = name;
  if (type.size() < 3 || std::string_view("<>|=").find(type[0]) == std::string_view::npos)
    IMAPSIM_FAIL(where, ": field '", name, "' has dtype '", type, "', expected e.g. '<f8'");
  f.big_endian = type[0] == '>';
  f.kind = type[1];
  int n = 0;
  for (std::size_t i = 2; i < type.size(); ++i) {
    if (type[i] < '0' || type[i] > '9' || n > 1'000'000)
      IMAPSIM_FAIL(where, ": field '", name, "' has dtype '", type, "', expected e.g. '<f8'");
    n = n * 10 + (type[i] - '0');
  }
  bool ok = false;
  switch (f.kind) {
    case 'f': ok = n == 4 || n == 8; break;
    case 'i': case 'u': ok = n == 1 || n == 2 || n == 4 || n == 8; break;
    case 'b': ok = n == 1; break;
    case 'S': case 'V': ok = n > 0; break;
    case 'U': ok = n > 0; n *= 4; break;  // UCS-4 code points
    default: ok = false;
  }
  if (!ok) IMAPSIM_FAIL(where, ": field '", name, "' has unsupported dtype '", type, "'");
  f.item_bytes = n;
  return f;
}

ZarrDtype parse_dtype(const json& j, const std::string& where) {
  ZarrDtype d;
  auto add = [&](ZarrField f) {
    f.offset = d.record_bytes;
    const std::size_t bytes = f.count() * static_cast<std::size_t>(f.item_bytes);
    if (bytes > (1u << 24)) IMAPSIM_FAIL(where, ": field '", f.name, "' is implausibly large");
    d.record_bytes += bytes;
    d.fields.push_back(std::move(f));
  };
  if (j.is_string()) {
    add(parse_type("", j.get<std::string>(), where));
    return d;
  }
  if (!j.is_array() || j.empty()) IMAPSIM_FAIL(where, ": dtype must be a type string or a list of fields");
  for (std::size_t i = 0; i < j.size(); ++i) {
    const json& e = j[i];
    if (!e.is_array() || e.size() < 2 || e.size() > 3 || !e[0].is_string())
      IMAPSIM_FAIL(where, ": dtype[", i, "] must be [name, type] or [name, type, shape]");
    const std::string name = e[0].get<std::string>();
    if (!e[1].is_string())
      IMAPSIM_FAIL(where, ": dtype[", i, "] ('", name, "') is a nested structure, not supported");
    ZarrField f = parse_type(name, e[1].get<std::string>(), where);
    if (e.size() == 3) {
      if (!e[2].is_array()) IMAPSIM_FAIL(where, ": dtype[", i, "] ('", name, "') shape must be a list");
      for (const json& s : e[2]) {
        if (!s.is_number_integer() || s.get<std::int64_t>() < 0 || s.get<std::int64_t>() > 1'000'000)
          IMAPSIM_FAIL(where, ": dtype[", i, "] ('", name, "') has a bad shape ", e[2].dump());
        f.shape.push_back(s.get<std::int64_t>());
      }
    }
    for (const auto& other : d.fields)
      if (other.name == name) IMAPSIM_FAIL(where, ": dtype has field '", name, "' twice");
    add(std::move(f));
  }
  return d;
}

template <typename T>
T load(const unsigned char* p, bool big_endian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

std::int64_t positive_int(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 1 || !j[key][0].is_number_integer())
    IMAPSIM_FAIL(where, ": '", key, "' must be a one-element integer list (1-D arrays only), got ",
                 j.contains(key) ? j[key].dump() : std::string("nothing"));
  return j[key][0].get<std::int64_t>();
}

}  // namespace

std::size_t ZarrField::count() const {
  std::size_t n = 1;
  for (auto s : shape) n *= static_cast<std::size_t>(s);
  return n;
}

const ZarrField* ZarrDtype::find(std::string_view name) const {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

ZarrDtype parse_zarr_dtype(std::string_view dtype_json, const std::string& where) {
  json j;
  try {
    j = json::parse(dtype_json);
  } catch (const json::exception& e) {
    IMAPSIM_FAIL(where, ": dtype is not JSON: ", e.what());
  }
  return parse_dtype(j, where);
}

ZarrArray::ZarrArray(const fs::path& dir) : dir_(dir) {
  const fs::path meta = dir / ".zarray";
  if (!fs::is_regular_file(meta)) IMAPSIM_FAIL(meta.string(), ": missing (not a zarr v2 array)");
  const std::string where = meta.string();
  json j;
  try {
    j = json::parse(read_all(meta, "array metadata"));
  } catch (const json::exception& e) {
    IMAPSIM_FAIL(where, ": not valid JSON: ", e.what());
  }
  if (!j.is_object()) IMAPSIM_FAIL(where, ": must be a JSON object");
  if (!j.contains("zarr_format") || j["zarr_format"] != 2)
    IMAPSIM_FAIL(where, ": zarr_format must be 2, got ",
                 j.contains("zarr_format") ? j["zarr_format"].dump() : std::string("nothing"));
  size_ = positive_int(j, "shape", where);
  chunk_records_ = positive_int(j, "chunks", where);
  if (size_ < 0 || chunk_records_ <= 0)
    IMAPSIM_FAIL(where, ": shape ", size_, " / chunks ", chunk_records_, " out of range");
  if (!j.contains("dtype")) IMAPSIM_FAIL(where, ": 'dtype' missing");
  dtype_ = parse_dtype(j["dtype"], where);
  if (dtype_.record_bytes == 0) IMAPSIM_FAIL(where, ": records of zero bytes");
  if (static_cast<std::uint64_t>(chunk_records_) * dtype_.record_bytes > (1ull << 31))
    IMAPSIM_FAIL(where, ": chunks of ", chunk_records_, " records x ", dtype_.record_bytes,
                 " bytes exceed 2 GiB");
  if (j.contains("filters") && !j["filters"].is_null())
    IMAPSIM_FAIL(where, ": filters ", j["filters"].dump(), " are not supported");
  if (j.contains("compressor") && !j["compressor"].is_null()) {
    const json& c = j["compressor"];
    if (!c.is_object() || !c.contains("id") || c["id"] != "blosc")
      IMAPSIM_FAIL(where, ": compressor ", c.dump(), " is not supported (blosc or null only)");
    blosc_ = true;
  }
}

const ZarrField& ZarrArray::field(std::string_view name, std::size_t min_count) const {
  const ZarrField* f = dtype_.find(name);
  if (!f) IMAPSIM_FAIL((dir_ / ".zarray").string(), ": no field '", name, "' in the dtype");
  if (std::string_view("fiub").find(f->kind) == std::string_view::npos)
    IMAPSIM_FAIL((dir_ / ".zarray").string(), ": field '", name, "' is not numeric");
  if (f->count() < min_count)
    IMAPSIM_FAIL((dir_ / ".zarray").string(), ": field '", name, "' has ", f->count(),
                 " elements, expected at least ", min_count);
  return *f;
}

void ZarrArray::load_chunk(std::int64_t c) {
  const fs::path path = dir_ / std::to_string(c);
  // zarr would read a missing chunk as fill_value; l5kit never omits chunks, so a missing one
  // means a damaged copy and must not become a scene full of zeros.
  if (!fs::is_regular_file(path)) IMAPSIM_FAIL(path.string(), ": chunk file missing");
  const std::string raw = read_all(path, "chunk");
  compressed_bytes_read_ += raw.size();
  const std::size_t expected = static_cast<std::size_t>(chunk_records_) * dtype_.record_bytes;
  chunk_.resize(expected);
  if (!blosc_) {
    if (raw.size() != expected)
      IMAPSIM_FAIL(path.string(), ": uncompressed chunk has ", raw.size(), " bytes, expected ", expected);
    std::memcpy(chunk_.data(), raw.data(), expected);
  } else {
    std::size_t nbytes = 0;
    if (raw.size() < BLOSC_MIN_HEADER_LENGTH || blosc_cbuffer_validate(raw.data(), raw.size(), &nbytes) < 0)
      IMAPSIM_FAIL(path.string(), ": not a valid blosc buffer (", raw.size(), " bytes)");
    if (nbytes != expected)
      IMAPSIM_FAIL(path.string(), ": blosc header says ", nbytes, " bytes, the array needs ",
                   expected, " (", chunk_records_, " records of ", dtype_.record_bytes, ")");
    const int got = blosc_decompress_ctx(raw.data(), chunk_.data(), expected, 1);
    if (got < 0 || static_cast<std::size_t>(got) != expected)
      IMAPSIM_FAIL(path.string(), ": blosc decompression failed (code ", got, ")");
  }
  cached_chunk_ = c;
  ++chunks_loaded_;
}

const unsigned char* ZarrArray::record(std::int64_t i) {
  if (i < 0 || i >= size_)
    IMAPSIM_FAIL(dir_.string(), ": record ", i, " is outside the array's ", size_, " records");
  const std::int64_t c = i / chunk_records_;
  if (c != cached_chunk_) {
    cached_chunk_ = -1;  // a failed load must not leave a stale chunk behind
    load_chunk(c);
  }
  return chunk_.data() + static_cast<std::size_t>(i % chunk_records_) * dtype_.record_bytes;
}

double ZarrArray::number(const unsigned char* rec, const ZarrField& f, std::size_t k) {
  const unsigned char* p = rec + f.offset + k * static_cast<std::size_t>(f.item_bytes);
  switch (f.kind) {
    case 'f':
      return f.item_bytes == 4 ? static_cast<double>(load<float>(p, f.big_endian))
                               : load<double>(p, f.big_endian);
    case 'i': case 'u': case 'b':
      return static_cast<double>(integer(rec, f, k));
    default:
      IMAPSIM_CHECK(false, "field ", f.name, " is not numeric");
  }
  return 0;
}

std::int64_t ZarrArray::integer(const unsigned char* rec, const ZarrField& f, std::size_t k) {
  const unsigned char* p = rec + f.offset + k * static_cast<std::size_t>(f.item_bytes);
  const bool be = f.big_endian;
  if (f.kind == 'i') {
    switch (f.item_bytes) {
      case 1: return load<std::int8_t>(p, be);
      case 2: return load<std::int16_t>(p, be);
      case 4: return load<std::int32_t>(p, be);
      default: return load<std::int64_t>(p, be);
    }
  }
  if (f.kind == 'u' || f.kind == 'b') {
    std::uint64_t v = 0;
    switch (f.item_bytes) {
      case 1: v = load<std::uint8_t>(p, be); break;
      case 2: v = load<std::uint16_t>(p, be); break;
      case 4: v = load<std::uint32_t>(p, be); break;
      default: v = load<std::uint64_t>(p, be); break;
    }
    if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      IMAPSIM_FAIL("field '", f.name, "' value ", v, " does not fit a signed 64-bit integer");
    return static_cast<std::int64_t>(v);
  }
  IMAPSIM_CHECK(f.kind == 'f', "field ", f.name, " is not numeric");
  IMAPSIM_FAIL("field '", f.name, "' is floating point where an integer is expected");
}

}  // namespace imapsim
