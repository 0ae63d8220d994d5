#pragma once
// CRC-32C (Castagnoli), as TFRecord framing uses it.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace imapsim {

// CRC-32C of `data` (standard: init ~0, reflected, final xor ~0; "123456789" -> 0xE3069283).
std::uint32_t crc32c(const void* data, std::size_t size);
inline std::uint32_t crc32c(std::string_view data) { return crc32c(data.data(), data.size()); }

// TFRecord's masked CRC: ((c >> 15) | (c << 17)) + 0xa282ead8.
inline std::uint32_t mask_crc32c(std::uint32_t crc) {
  return ((crc >> 15) | (crc << 17)) + 0xa282ead8u;
}

}  // namespace imapsim
