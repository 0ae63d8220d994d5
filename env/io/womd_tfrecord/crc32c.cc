// Hand-written because Debian 12 ships no C++ CRC-32C library (google/crc32c is not packaged,
// absl in bookworm predates absl/crc, protobuf keeps its own internal). Uses the SSE4.2 crc32
// instruction when the CPU has it (checked at run time) and slicing-by-8 tables otherwise; both
// give identical results, checked against each other in the tests.
#include "env/io/womd_tfrecord/crc32c.h"

#include <array>
#include <cstring>

#if defined(__x86_64__)
#include <nmmintrin.h>
#endif

namespace imapsim {

namespace detail {
std::uint32_t crc32c_portable(std::uint32_t crc, const unsigned char* p, std::size_t n);
std::uint32_t crc32c_hardware(std::uint32_t crc, const unsigned char* p, std::size_t n);
bool crc32c_has_hardware();
}  // namespace detail

namespace {
constexpr std::uint32_t kPoly = 0x82F63B78u;  // reflected Castagnoli polynomial

using Tables = std::array<std::array<std::uint32_t, 256>, 8>;

constexpr Tables make_tables() {
  Tables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ kPoly : c >> 1;
    t[0][i] = c;
  }
  for (std::uint32_t i = 0; i < 256; ++i)
    for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  return t;
}
constexpr Tables kTables = make_tables();
}  // namespace

namespace detail {

std::uint32_t crc32c_portable(std::uint32_t crc, const unsigned char* p, std::size_t n) {
  while (n >= 8) {
    std::uint32_t lo, hi;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= crc;  // little-endian host assumed (x86-64, aarch64)
    crc = kTables[7][lo & 0xFF] ^ kTables[6][(lo >> 8) & 0xFF] ^ kTables[5][(lo >> 16) & 0xFF] ^
          kTables[4][lo >> 24] ^ kTables[3][hi & 0xFF] ^ kTables[2][(hi >> 8) & 0xFF] ^
          kTables[1][(hi >> 16) & 0xFF] ^ kTables[0][hi >> 24];
    p += 8;
    n -= 8;
  }
  while (n--) crc = (crc >> 8) ^ kTables[0][(crc ^ *p++) & 0xFF];
  return crc;
}

#if defined(__x86_64__)
__attribute__((target("sse4.2"))) std::uint32_t crc32c_hardware(std::uint32_t crc,
                                                                const unsigned char* p,
                                                                std::size_t n) {
  std::uint64_t c = crc;
  while (n >= 8) {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    c = _mm_crc32_u64(c, v);
    p += 8;
    n -= 8;
  }
  auto c32 = static_cast<std::uint32_t>(c);
  while (n--) c32 = _mm_crc32_u8(c32, *p++);
  return c32;
}
bool crc32c_has_hardware() {
  static const bool has = __builtin_cpu_supports("sse4.2");
  return has;
}
#else
std::uint32_t crc32c_hardware(std::uint32_t crc, const unsigned char* p, std::size_t n) {
  return crc32c_portable(crc, p, n);
}
bool crc32c_has_hardware() { return false; }
#endif

}  // namespace detail

std::uint32_t crc32c(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  const std::uint32_t c = detail::crc32c_has_hardware() ? detail::crc32c_hardware(~0u, p, size)
                                                        : detail::crc32c_portable(~0u, p, size);
  return ~c;
}

}  // namespace imapsim
