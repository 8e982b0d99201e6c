// CRC-32 of IEEE 802.3 (zlib, PNG): reflected polynomial 0xEDB88320, initial
// value 0xFFFFFFFF, final XOR 0xFFFFFFFF; check value crc32("123456789") =
// 0xCBF43926. The 256-entry table is built at compile time (1 KiB of
// read-only data), so the scrub of a table costs one lookup per byte.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace starcal::common {

namespace detail {
constexpr std::array<std::uint32_t, 256> make_crc32_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t n = 0; n < 256u; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t[n] = c;
  }
  return t;
}
inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();
}  // namespace detail

/// Running CRC: start with kCrc32Init, feed bytes with crc32_update, finish with crc32_final.
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFu;

constexpr std::uint32_t crc32_update(std::uint32_t state, const std::uint8_t* data, std::size_t len) {
  for (std::size_t k = 0; k < len; ++k) {
    state = detail::kCrc32Table[(state ^ data[k]) & 0xFFu] ^ (state >> 8);
  }
  return state;
}

constexpr std::uint32_t crc32_final(std::uint32_t state) { return state ^ 0xFFFFFFFFu; }

/// CRC-32 of one buffer.
constexpr std::uint32_t crc32(const std::uint8_t* data, std::size_t len) {
  return crc32_final(crc32_update(kCrc32Init, data, len));
}

}  // namespace starcal::common
