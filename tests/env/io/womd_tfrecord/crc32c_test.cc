#include "env/io/womd_tfrecord/crc32c.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace imapsim {
namespace detail {
std::uint32_t crc32c_portable(std::uint32_t crc, const unsigned char* p, std::size_t n);
std::uint32_t crc32c_hardware(std::uint32_t crc, const unsigned char* p, std::size_t n);
}  // namespace detail

namespace {

TEST(Crc32c, KnownAnswer) {
  EXPECT_EQ(crc32c("123456789"), 0xE3069283u);
  EXPECT_EQ(crc32c(""), 0u);
  // RFC 3720 B.4: 32 bytes of zeros.
  EXPECT_EQ(crc32c(std::string(32, '\0')), 0x8A9136AAu);
  EXPECT_EQ(crc32c(std::string(32, '\xff')), 0x62A8AB43u);
}

TEST(Crc32c, HardwareAndPortablePathsAgree) {
  std::mt19937_64 rng(42);
  std::string data(1000, '\0');
  for (char& c : data) c = static_cast<char>(rng());
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  for (std::size_t n : {0, 1, 7, 8, 9, 63, 64, 65, 999, 1000})
    EXPECT_EQ(detail::crc32c_portable(~0u, p + (1000 - n), n),
              detail::crc32c_hardware(~0u, p + (1000 - n), n))
        << "length " << n;
}

TEST(Crc32c, MaskMatchesTfRecordDefinition) {
  const std::uint32_t c = 0x12345678u;
  EXPECT_EQ(mask_crc32c(c), ((c >> 15) | (c << 17)) + 0xa282ead8u);
  EXPECT_NE(mask_crc32c(c), c);
}

}  // namespace
}  // namespace imapsim
