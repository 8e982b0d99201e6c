// The slice-by-4 CRC-32 (common/crc32.hpp) against the CRC's definition, one
// bit at a time: every length, start offset (alignment) and split of a
// running CRC into pieces, over random bytes. The packed table's CRC is part
// of the file format, so the fast form must give the same value everywhere
// (this test also runs on the big-endian PowerPC build).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "starcal/common/crc32.hpp"

namespace sc = starcal::common;

namespace {

/// The definition: reflected polynomial 0xEDB88320, one bit at a time.
std::uint32_t crc32_bitwise(const std::uint8_t* data, std::size_t len) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t k = 0; k < len; ++k) {
    c ^= data[k];
    for (int b = 0; b < 8; ++b) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
  }
  return c ^ 0xFFFFFFFFu;
}

constexpr std::uint8_t kCheck[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
static_assert(sc::crc32(kCheck, 9) == 0xCBF43926u, "check value, evaluated at compile time");
static_assert(sc::crc32(kCheck, 0) == 0u, "empty CRC");

TEST(Crc32, SliceTablesExtendTheByteTable) {
  const auto& t = sc::detail::kCrc32Tables;
  for (std::size_t n = 0; n < 256u; ++n) {
    const std::uint8_t one[4] = {static_cast<std::uint8_t>(n), 0, 0, 0};
    // Table k: byte n then k zero bytes, from state 0 (no init, no final XOR).
    for (std::size_t k = 0; k < 4u; ++k) {
      EXPECT_EQ(t[k][n], sc::detail::crc32_update_bytewise(0u, one, k + 1u)) << "table " << k << " entry " << n;
    }
  }
}

TEST(Crc32, EveryLengthAndOffsetMatchesTheDefinition) {
  std::mt19937 rng(20171224u);
  std::vector<std::uint8_t> buf(600);
  for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
  for (std::size_t off = 0; off < 8u; ++off) {
    for (std::size_t len = 0; len + off <= 300u; ++len) {
      const std::uint8_t* p = buf.data() + off;
      ASSERT_EQ(sc::crc32(p, len), crc32_bitwise(p, len)) << "offset " << off << " length " << len;
    }
  }
}

TEST(Crc32, RunningCrcOverRandomPiecesMatchesOneShot) {
  std::mt19937 rng(4242u);
  std::vector<std::uint8_t> buf(5000);
  for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t off = rng() % 16u;
    const std::size_t len = rng() % (buf.size() - off);
    const std::uint8_t* p = buf.data() + off;
    std::uint32_t state = sc::kCrc32Init;
    std::size_t done = 0;
    while (done < len) {  // pieces of 0..13 bytes, as a member-by-member scrub feeds them
      const std::size_t piece = std::min<std::size_t>(rng() % 14u, len - done);
      state = sc::crc32_update(state, p + done, piece);
      done += piece;
    }
    ASSERT_EQ(sc::crc32_final(state), crc32_bitwise(p, len)) << "trial " << trial;
    ASSERT_EQ(sc::crc32(p, len), sc::crc32_final(sc::detail::crc32_update_bytewise(sc::kCrc32Init, p, len)));
  }
}

}  // namespace
