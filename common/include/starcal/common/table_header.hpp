// Reading and structurally checking a packed table's header (layout in
// table_layout.hpp). Shared by the flight decoder and the ground inspector so
// that both refuse exactly the same buffers for the same reasons.
//
// Check order (the first failure is reported):
//   1. buffer null or shorter than header + CRC          -> kTooShort
//   2. magic                                              -> kBadMagic
//   3. format version                                     -> kBadVersion
//   4. scalar kind known and width byte consistent        -> kBadScalarKind
//   5. declared total size <= buffer length               -> kTooShort
//   6. nx, ny in [kMinMeshDim, kMaxMeshDim]               -> kDimensionOutOfRange
//   7. version 1: declared total size == size implied by kind, nx, ny;
//      version 2: the body, then 8..kMaxBlockRegion bytes of blocks, a
//      multiple of 4                                      -> kSizeMismatch
// For version 2 the geometry's crc_offset is total size - 4 (the blocks lie
// in [body_end, crc_offset); table_blocks.hpp walks them).
// The size field is bounded by the buffer (5) before anything uses it, and
// the CRC (table_crc_ok) only runs over the bounded range. Every other field
// is covered by the CRC and checked after it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"

namespace starcal::common {

struct TableHeader {
  std::uint32_t magic = 0;
  std::uint16_t version = 0;
  std::uint8_t kind = 0;
  std::uint8_t width = 0;
  std::uint32_t total_size = 0;
  std::uint16_t detector_width = 0;
  std::uint16_t detector_height = 0;
  std::uint16_t nx = 0;
  std::uint16_t ny = 0;
  std::uint8_t q_px = 0;
  std::uint8_t q_coef = 0;
  std::uint8_t q_inv_scale = 0;
  std::uint8_t q_inv_cell = 0;
  std::uint8_t q_guess_lin = 0;
  std::uint8_t q_guess_off = 0;
  std::uint8_t lookup_steps = 0;
  std::uint8_t reserved8 = 0;
  std::uint32_t reserved32 = 0;
  TableGeometry geometry{};  ///< valid once parse_table_header returned kOk
  std::uint32_t stored_crc = 0;  ///< valid once parse_table_header returned kOk
};

/// The Q byte of a class (meaningful for kFixed only).
constexpr std::uint8_t header_q(const TableHeader& h, QClass c) {
  switch (c) {
    case QClass::kPx: return h.q_px;
    case QClass::kCoef: return h.q_coef;
    case QClass::kInvScale: return h.q_inv_scale;
    case QClass::kInvCell: return h.q_inv_cell;
    case QClass::kGuessLin: return h.q_guess_lin;
    case QClass::kGuessOff: return h.q_guess_off;
  }
  return 0;
}

inline TableStatus parse_table_header(const std::uint8_t* bytes, std::size_t len, TableHeader& h) {
  h = TableHeader{};
  if (bytes == nullptr || len < kHeaderSize + kCrcSize) return TableStatus::kTooShort;
  h.magic = get_u32(bytes + hdr::kMagic);
  h.version = get_u16(bytes + hdr::kVersion);
  h.kind = get_u8(bytes + hdr::kKind);
  h.width = get_u8(bytes + hdr::kWidth);
  h.total_size = get_u32(bytes + hdr::kTotalSize);
  h.detector_width = get_u16(bytes + hdr::kDetWidth);
  h.detector_height = get_u16(bytes + hdr::kDetHeight);
  h.nx = get_u16(bytes + hdr::kNx);
  h.ny = get_u16(bytes + hdr::kNy);
  h.q_px = get_u8(bytes + hdr::kQPx);
  h.q_coef = get_u8(bytes + hdr::kQCoef);
  h.q_inv_scale = get_u8(bytes + hdr::kQInvScale);
  h.q_inv_cell = get_u8(bytes + hdr::kQInvCell);
  h.q_guess_lin = get_u8(bytes + hdr::kQGuessLin);
  h.q_guess_off = get_u8(bytes + hdr::kQGuessOff);
  h.lookup_steps = get_u8(bytes + hdr::kLookupSteps);
  h.reserved8 = get_u8(bytes + hdr::kReserved8);
  h.reserved32 = get_u32(bytes + hdr::kReserved32);
  if (h.magic != kTableMagic) return TableStatus::kBadMagic;
  if (h.version != kFormatVersionPlain && h.version != kFormatVersionBlocks) return TableStatus::kBadVersion;
  const std::size_t width = scalar_width(h.kind);
  if (width == 0u || h.width != width) return TableStatus::kBadScalarKind;
  if (h.total_size > len) return TableStatus::kTooShort;
  if (h.nx < kMinMeshDim || h.nx > kMaxMeshDim || h.ny < kMinMeshDim || h.ny > kMaxMeshDim) {
    return TableStatus::kDimensionOutOfRange;
  }
  h.geometry = table_geometry(width, h.nx, h.ny);
  if (h.version == kFormatVersionPlain) {
    if (h.total_size != h.geometry.total_size) return TableStatus::kSizeMismatch;
  } else {
    const std::size_t body = h.geometry.body_end;
    if (h.total_size < h.geometry.total_size + kBlockHeaderSize || h.total_size - h.geometry.total_size > kMaxBlockRegion ||
        (h.total_size - body) % 4u != 0u) {
      return TableStatus::kSizeMismatch;
    }
    h.geometry.crc_offset = h.total_size - kCrcSize;
    h.geometry.total_size = h.total_size;
  }
  h.stored_crc = get_u32(bytes + h.geometry.crc_offset);
  return TableStatus::kOk;
}

/// CRC check of a table whose header parsed kOk.
inline bool table_crc_ok(const std::uint8_t* bytes, const TableHeader& h) {
  return crc32(bytes, h.geometry.crc_offset) == h.stored_crc;
}

}  // namespace starcal::common
