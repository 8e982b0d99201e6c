// The star-weight block (BlockTag::kStarSigma) of a version-2 table: for
// every mesh cell, the 1σ error of a corrected star direction in that cell,
// per sensor axis (ΔLx, ΔLy of the paper's eqs. 11-12), fitted on the ground
// (ground/fit/star_sigma.hpp). Attitude determination (QUEST, ESOQ, SVD)
// weights each star by 1/σ²; a wide-field tracker's σ grows towards the edge
// of its field, so one σ for all stars misweights them.
//
// Payload (offsets from the payload's start, little-endian):
//   [0, 4)         u32 cells      (nx-1)·(ny-1) of the table, index j·(nx-1)+i
//   [4, 8)         u32 reserved   0
//   [8, 8 + 4·C)   per cell: u16 sigma_x, u16 sigma_y, in units of 2^-8 arcsec
// The payload length is exactly 8 + 4·C. The unit is the same for every
// stored kind, so that the double, float and fixed-point runtimes return the
// same σ exactly (a u16 times 2^-8 is exact in float).
//
// The block is optional (not "must understand"): a runtime that does not
// know it corrects the stars as before and returns no σ. Range: every σ in
// [kSigmaMinRaw, kSigmaMaxRaw] raw, i.e. (0, 256) arcsec; 0 (no estimate)
// is refused with kOutOfRange, a wrong cell count or length with kBadBlock,
// non-zero reserved bytes with kReservedNonZero. docs/table-format.md.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_blocks.hpp"

namespace starcal::common {

namespace sigma_blk {
inline constexpr std::size_t kCells = 0;     // u32
inline constexpr std::size_t kReserved = 4;  // u32, 0
inline constexpr std::size_t kValues = 8;    // u16 sigma_x, u16 sigma_y per cell
inline constexpr std::size_t kPerCell = 4;   // bytes per cell
}  // namespace sigma_blk

/// Fractional bits of a stored σ (arcsec): raw = σ·2^kSigmaQ.
inline constexpr std::int32_t kSigmaQ = 8;
inline constexpr std::uint16_t kSigmaMinRaw = 1u;       ///< 2^-8 arcsec
inline constexpr std::uint16_t kSigmaMaxRaw = 65535u;   ///< 255.996 arcsec

constexpr std::size_t sigma_payload_size(std::size_t cells) { return sigma_blk::kValues + sigma_blk::kPerCell * cells; }

/// The block's own checks against a table of `cells` cells: its length, the
/// cell count, the reserved word, every σ in range.
inline TableStatus check_sigma_block(const std::uint8_t* bytes, const BlockRef& b, std::size_t cells) {
  if (b.length != sigma_payload_size(cells)) return TableStatus::kBadBlock;
  const std::uint8_t* p = bytes + b.payload_offset;
  if (get_u32(p + sigma_blk::kCells) != cells) return TableStatus::kBadBlock;
  if (get_u32(p + sigma_blk::kReserved) != 0u) return TableStatus::kReservedNonZero;
  for (std::size_t c = 0; c < 2u * cells; ++c) {  // bounded by the caller's capacity
    if (get_u16(p + sigma_blk::kValues + 2u * c) < kSigmaMinRaw) return TableStatus::kOutOfRange;
  }
  return TableStatus::kOk;
}

}  // namespace starcal::common
