// CRC-32 of IEEE 802.3 (zlib, PNG): reflected polynomial 0xEDB88320, initial
// value 0xFFFFFFFF, final XOR 0xFFFFFFFF; check value crc32("123456789") =
// 0xCBF43926. The packed table's CRC is part of the file format, and the
// ground and the flight runtime compute it with this one function.
//
// Slice-by-4: four 256-entry tables built at compile time (4 KiB of
// read-only data; the byte-at-a-time form needs the first table only, 1 KiB),
// so that four bytes cost four lookups and one exclusive-or with the state
// instead of four dependent table steps. The word is assembled from the bytes
// in their stream order (byte k at bits 8k, the reflected CRC's order), never
// read through a wider pointer: the result is defined by the bytes alone, on
// little- and big-endian processors, at any alignment. The last len % 4
// bytes go byte by byte.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace starcal::common {

namespace detail {

/// kCrc32Tables[0] is the byte-at-a-time table: the CRC of one byte n.
/// kCrc32Tables[k][n] is the CRC step of byte n followed by k zero bytes, so
/// that the four bytes of a word are looked up independently.
using Crc32Tables = std::array<std::array<std::uint32_t, 256>, 4>;

constexpr Crc32Tables make_crc32_tables() {
  Crc32Tables t{};
  for (std::uint32_t n = 0; n < 256u; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t[0][n] = c;
  }
  for (std::size_t k = 1; k < 4u; ++k) {
    for (std::size_t n = 0; n < 256u; ++n) {
      const std::uint32_t prev = t[k - 1][n];
      t[k][n] = t[0][prev & 0xFFu] ^ (prev >> 8);
    }
  }
  return t;
}
inline constexpr Crc32Tables kCrc32Tables = make_crc32_tables();

/// One byte at a time (the definition; also the tail of crc32_update).
constexpr std::uint32_t crc32_update_bytewise(std::uint32_t state, const std::uint8_t* data, std::size_t len) {
  for (std::size_t k = 0; k < len; ++k) {
    state = kCrc32Tables[0][(state ^ data[k]) & 0xFFu] ^ (state >> 8);
  }
  return state;
}

}  // namespace detail

/// Running CRC: start with kCrc32Init, feed bytes with crc32_update, finish with crc32_final.
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFu;

constexpr std::uint32_t crc32_update(std::uint32_t state, const std::uint8_t* data, std::size_t len) {
  // One base pointer per table: the index then scales inside the load
  // (one instruction per lookup on ARMv7-M instead of an add and a load).
  const std::uint32_t* t0 = detail::kCrc32Tables[0].data();
  const std::uint32_t* t1 = detail::kCrc32Tables[1].data();
  const std::uint32_t* t2 = detail::kCrc32Tables[2].data();
  const std::uint32_t* t3 = detail::kCrc32Tables[3].data();
  const std::size_t words = len / 4u;
  auto word = [t0, t1, t2, t3](std::uint32_t st, const std::uint8_t* p) {
    const std::uint32_t v = st ^ (static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                                  (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24));
    return t3[v & 0xFFu] ^ t2[(v >> 8) & 0xFFu] ^ t1[(v >> 16) & 0xFFu] ^ t0[v >> 24];
  };
  // Two words per pass: half the loop's own compare and branch.
  for (std::size_t w = 0; w + 1u < words; w += 2u) {  // bounded by len
    state = word(word(state, data + 4u * w), data + 4u * w + 4u);
  }
  if ((words & 1u) != 0u) state = word(state, data + 4u * (words - 1u));
  return detail::crc32_update_bytewise(state, data + 4u * words, len - 4u * words);
}

constexpr std::uint32_t crc32_final(std::uint32_t state) { return state ^ 0xFFFFFFFFu; }

/// CRC-32 of one buffer.
constexpr std::uint32_t crc32(const std::uint8_t* data, std::size_t len) {
  return crc32_final(crc32_update(kCrc32Init, data, len));
}

}  // namespace starcal::common
