#pragma once
// gzip decompression for scene files (zlib stays inside gzip.cc). Internal to imapsim_io.
#include <cstddef>
#include <string>
#include <string_view>

namespace imapsim::io {

// A decompressed scene larger than this is refused, so a "zip bomb" fails instead of exhausting
// memory (the largest WOMD scene here is under 3 MB of JSON).
inline constexpr std::size_t kMaxDecompressedBytes = std::size_t{1} << 30;

// True when `bytes` starts with the gzip magic 1f 8b.
bool is_gzip(std::string_view bytes);

// Decompresses a whole gzip stream (several members are concatenated, as gzip does). Throws
// imapsim::Error naming `source` on corrupt or truncated data, trailing garbage, or output above
// max_output bytes.
std::string gunzip(std::string_view compressed, const std::string& source,
                   std::size_t max_output = kMaxDecompressedBytes);

// Up to `max_output` leading bytes of the decompressed stream, or "" when they cannot be
// decoded; never throws. For format probes that look at the first bytes of a file.
std::string gunzip_prefix(std::string_view compressed, std::size_t max_output);

}  // namespace imapsim::io
