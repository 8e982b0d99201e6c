// The tests' one way to re-seal an edited table: recompute its CRC-32 where
// the loader looks for it, so that a test (or the table fuzzer) reaches the
// checks behind the CRC. Version 1 keeps the CRC right after the body (the
// offset the header's dimensions imply); version 2 keeps it in the last 4
// bytes of the declared total size, after the blocks (docs/table-format.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/common/table_layout.hpp"

namespace starcal::testing {

/// The offset the loader reads the CRC from, or 0 if the header does not
/// give one that fits in `size` bytes (then nothing can be sealed).
inline std::size_t crc_offset_of(const std::uint8_t* t, std::size_t size) {
  if (size < common::kHeaderSize + common::kCrcSize) return 0u;
  if (common::get_u16(t + common::hdr::kVersion) == common::kFormatVersionBlocks) {
    const std::size_t total = common::get_u32(t + common::hdr::kTotalSize);
    if (total < common::kHeaderSize + common::kCrcSize || total > size) return 0u;
    return total - common::kCrcSize;
  }
  const std::size_t width = common::scalar_width(t[common::hdr::kKind]);
  const std::uint16_t nx = common::get_u16(t + common::hdr::kNx);
  const std::uint16_t ny = common::get_u16(t + common::hdr::kNy);
  if (width == 0u || nx < 2u || ny < 2u) return 0u;
  const auto g = common::table_geometry(width, nx, ny);
  if (g.crc_offset + common::kCrcSize > size) return 0u;
  return g.crc_offset;
}

/// Re-seals a (possibly edited) table in place; a no-op if its header gives
/// no CRC offset inside the buffer. Returns whether it sealed.
inline bool reseal(std::uint8_t* t, std::size_t size) {
  const std::size_t at = crc_offset_of(t, size);
  if (at == 0u) return false;
  common::put_u32(t + at, common::crc32(t, at));
  return true;
}

inline bool reseal(std::vector<std::uint8_t>& t) { return reseal(t.data(), t.size()); }

}  // namespace starcal::testing
