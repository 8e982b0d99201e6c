// Appending the star-weight block (table_sigma_block.hpp) to a packed table:
// the ground fitter's writer (ground/fit/star_sigma.cpp) and the flight
// tests' packer use this one encoder. Works in double: ground/test side.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_encoder.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/common/table_sigma_block.hpp"

namespace starcal::common {

/// σ (arcsec) as stored: rounded to 2^-8 arcsec, at least one unit (a σ
/// below 2^-9 arcsec is stored as 2^-8: the weight of a perfect star is
/// large, never infinite). False when σ is not finite, negative, or too large
/// for the block (>= 256 arcsec).
inline bool sigma_to_raw(double sigma_arcsec, std::uint16_t& raw) {
  if (!std::isfinite(sigma_arcsec) || sigma_arcsec < 0.0) return false;
  const double r = std::nearbyint(std::ldexp(sigma_arcsec, kSigmaQ));
  if (r > static_cast<double>(kSigmaMaxRaw)) return false;
  raw = r < 1.0 ? kSigmaMinRaw : static_cast<std::uint16_t>(r);
  return true;
}

/// Bytes the block adds to a table of `cells` cells (header, payload, padding).
constexpr std::size_t sigma_block_size(std::size_t cells) {
  return kBlockHeaderSize + block_padded_length(sigma_payload_size(cells));
}

/// Appends the block to the valid table table[0, size) (version 1 or 2,
/// without a star-weight block; blocks already there are kept): sigma_x[c],
/// sigma_y[c] in arcsec for each of the table's (nx-1)·(ny-1) cells. The
/// table becomes version 2, its total size and CRC are rewritten. On any
/// error the table is left as it was.
inline EncodeError append_sigma_block(std::uint8_t* table, std::size_t& size, std::size_t capacity,
                                      const double* sigma_x, const double* sigma_y) {
  if (table == nullptr || sigma_x == nullptr || sigma_y == nullptr || size < kHeaderSize + kCrcSize) {
    return EncodeError::kMissingArray;
  }
  const std::size_t nx = get_u16(table + hdr::kNx), ny = get_u16(table + hdr::kNy);
  if (nx < kMinMeshDim || ny < kMinMeshDim) return EncodeError::kBadDimensions;
  const std::size_t cells = (nx - 1u) * (ny - 1u);
  const std::size_t w = scalar_width(get_u8(table + hdr::kKind));
  const std::size_t body_end = table_geometry(w, nx, ny).body_end;
  const std::size_t block = sigma_block_size(cells);
  const std::size_t total = size + block;
  if (total > capacity) return EncodeError::kBufferTooSmall;
  if (total - kCrcSize - body_end > kMaxBlockRegion) return EncodeError::kBadBlock;
  for (std::size_t c = 0; c < cells; ++c) {  // every value first: nothing written on failure
    std::uint16_t rx = 0, ry = 0;
    if (!std::isfinite(sigma_x[c]) || !std::isfinite(sigma_y[c])) return EncodeError::kNonFinite;
    if (!sigma_to_raw(sigma_x[c], rx) || !sigma_to_raw(sigma_y[c], ry)) return EncodeError::kBadBlock;
  }
  std::uint8_t* b = table + (size - kCrcSize);  // the block replaces the old CRC
  for (std::size_t k = 0; k < block; ++k) b[k] = 0u;
  put_u16(b + blk::kTag, static_cast<std::uint16_t>(BlockTag::kStarSigma));
  put_u16(b + blk::kFlags, 0u);  // optional: a runtime that skips it corrects as before
  put_u32(b + blk::kLength, static_cast<std::uint32_t>(sigma_payload_size(cells)));
  std::uint8_t* p = b + kBlockHeaderSize;
  put_u32(p + sigma_blk::kCells, static_cast<std::uint32_t>(cells));
  for (std::size_t c = 0; c < cells; ++c) {
    std::uint16_t rx = 0, ry = 0;
    (void)sigma_to_raw(sigma_x[c], rx);
    (void)sigma_to_raw(sigma_y[c], ry);
    put_u16(p + sigma_blk::kValues + sigma_blk::kPerCell * c, rx);
    put_u16(p + sigma_blk::kValues + sigma_blk::kPerCell * c + 2u, ry);
  }
  put_u16(table + hdr::kVersion, kFormatVersionBlocks);
  put_u32(table + hdr::kTotalSize, static_cast<std::uint32_t>(total));
  put_u32(table + total - kCrcSize, crc32(table, total - kCrcSize));
  size = total;
  return EncodeError::kNone;
}

}  // namespace starcal::common
