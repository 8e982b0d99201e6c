// The recalibration block (BlockTag::kRecalibration) of a version-2 table:
// where a table recalibrated from identified stars came from (the CRC-32 and
// size of the table it was derived from) and the change of optics it holds.
// Informational only: the change is already in the table's own f, x0, y0 and
// polynomial, so the block is written without "must understand" and no
// runtime reads its numbers. The layout is checked (length, reserved bytes)
// so that a damaged block is refused like any other. Byte by byte in
// docs/table-format.md.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/table_blocks.hpp"

namespace starcal::common {

namespace recal_blk {
inline constexpr std::size_t kBaseCrc = 0;     // u32 CRC-32 of the base table (0 with a nominal start)
inline constexpr std::size_t kBaseSize = 4;    // u32 bytes of the base table (0 with a nominal start)
inline constexpr std::size_t kStart = 8;       // u8 0 nominal pinhole, 1 base table
inline constexpr std::size_t kReserved = 9;    // 7 bytes, 0
inline constexpr std::size_t kReservedEnd = 16;
inline constexpr std::size_t kDeltaF = 16;     // f64 change of f, px
inline constexpr std::size_t kDeltaX0 = 24;    // f64 change of x0, px
inline constexpr std::size_t kDeltaY0 = 32;    // f64 change of y0, px
inline constexpr std::size_t kRadial = 40;     // f64 radial coefficient k added to rx5, rx7, ry6, ry8, px
inline constexpr std::size_t kLength = 48;     // payload bytes
}  // namespace recal_blk

inline constexpr std::uint8_t kRecalStartNominal = 0u;
inline constexpr std::uint8_t kRecalStartTable = 1u;

/// The block's own checks: its length, the start byte, zero reserved bytes.
inline TableStatus check_recalibration_block(const std::uint8_t* bytes, const BlockRef& b) {
  if (b.length != recal_blk::kLength) return TableStatus::kBadBlock;
  const std::uint8_t* p = bytes + b.payload_offset;
  if (p[recal_blk::kStart] > kRecalStartTable) return TableStatus::kBadBlock;
  for (std::size_t k = recal_blk::kReserved; k < recal_blk::kReservedEnd; ++k) {
    if (p[k] != 0u) return TableStatus::kReservedNonZero;
  }
  return TableStatus::kOk;
}

}  // namespace starcal::common
