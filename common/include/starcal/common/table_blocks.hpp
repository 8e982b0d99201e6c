// Optional tagged blocks: how format version 2 extends the packed table
// without a new version for each addition (layout of the body in
// table_layout.hpp; docs/table-format.md byte by byte).
//
// A version-2 table is the version-1 body (header, scalars, cell flags, zero
// padding to 4 bytes), then one or more blocks, then the CRC-32 of every byte
// before it. Each block:
//   [0, 8)        block header: u16 tag, u16 flags, u32 payload length L
//   [8, 8 + L)    payload (its layout is the tag's: one header per kind)
//   then 0..3     zero padding to a multiple of 4
// The table header's total size covers all blocks. A reader walks the blocks
// in order (at most kMaxTableBlocks) and refuses: a block that overruns the
// region (kBadBlock), flag bits it does not know or non-zero padding
// (kReservedNonZero), tag 0 or a tag seen twice (kBadBlock), an unknown tag
// whose flags say "must understand" (kUnknownBlock); an unknown optional
// block is skipped. A version-2 table without a block is refused
// (kBadBlock): a table with no blocks is written as version 1.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"

namespace starcal::common {

/// Block kinds. Numbers are part of the format; never reuse one.
enum class BlockTag : std::uint16_t {
  kScurve = 1,   ///< pixel-phase (S-curve) correction, table_scurve_block.hpp
  kThermal = 2,  ///< temperature model of the optics, table_thermal_block.hpp (optional)
  kRecalibration = 3,  ///< provenance of a recalibration from stars, table_recalibration_block.hpp (optional)
  kStarSigma = 4,      ///< per-cell 1σ of a star direction (star weights), table_sigma_block.hpp (optional)
};

/// Block header byte offsets (relative to the block's start).
namespace blk {
inline constexpr std::size_t kTag = 0;     // u16 BlockTag
inline constexpr std::size_t kFlags = 2;   // u16 kBlockMustUnderstand, other bits 0
inline constexpr std::size_t kLength = 4;  // u32 payload bytes, without the padding
inline constexpr std::size_t kHeaderSize = kBlockHeaderSize;
}  // namespace blk

/// A reader that does not know the tag must refuse the table.
inline constexpr std::uint16_t kBlockMustUnderstand = 0x0001u;
inline constexpr std::uint16_t kBlockKnownFlags = kBlockMustUnderstand;
inline constexpr std::size_t kBlockAlign = 4u;
/// Format-wide limits: blocks per table, and bytes of all blocks together
/// (so that a loader can bound a table's size before reading it).
inline constexpr std::size_t kMaxTableBlocks = 8u;
static_assert(kMaxBlockRegion % kBlockAlign == 0u, "block region limit aligned");

/// The tags this version of the code understands.
constexpr bool block_tag_known(std::uint16_t tag) {
  return tag == static_cast<std::uint16_t>(BlockTag::kScurve) || tag == static_cast<std::uint16_t>(BlockTag::kThermal) ||
         tag == static_cast<std::uint16_t>(BlockTag::kRecalibration) ||
         tag == static_cast<std::uint16_t>(BlockTag::kStarSigma);
}

constexpr std::size_t block_padded_length(std::size_t payload) {
  return (payload + (kBlockAlign - 1u)) & ~(kBlockAlign - 1u);
}

struct BlockRef {
  std::uint16_t tag = 0;
  std::uint16_t flags = 0;
  std::size_t payload_offset = 0;  ///< from the start of the table
  std::size_t length = 0;          ///< payload bytes
};

struct BlockList {
  std::size_t count = 0;
  BlockRef blocks[kMaxTableBlocks]{};
  /// The block with this tag, or nullptr.
  const BlockRef* find(BlockTag tag) const {
    for (std::size_t k = 0; k < count && k < kMaxTableBlocks; ++k) {
      if (blocks[k].tag == static_cast<std::uint16_t>(tag)) return &blocks[k];
    }
    return nullptr;
  }
};

namespace detail {
/// One block at `at` within [at, end): its reference and the offset after it.
inline TableStatus read_block(const std::uint8_t* bytes, std::size_t at, std::size_t end, BlockRef& b,
                              std::size_t& next) {
  if (end - at < blk::kHeaderSize) return TableStatus::kBadBlock;
  b.tag = get_u16(bytes + at + blk::kTag);
  b.flags = get_u16(bytes + at + blk::kFlags);
  b.length = get_u32(bytes + at + blk::kLength);
  b.payload_offset = at + blk::kHeaderSize;
  if (b.tag == 0u) return TableStatus::kBadBlock;
  if ((b.flags & ~kBlockKnownFlags) != 0u) return TableStatus::kReservedNonZero;
  const std::size_t room = end - b.payload_offset;
  if (b.length > room || block_padded_length(b.length) > room) return TableStatus::kBadBlock;
  next = b.payload_offset + block_padded_length(b.length);
  for (std::size_t k = b.payload_offset + b.length; k < next; ++k) {
    if (bytes[k] != 0u) return TableStatus::kReservedNonZero;
  }
  if (!block_tag_known(b.tag) && (b.flags & kBlockMustUnderstand) != 0u) return TableStatus::kUnknownBlock;
  return TableStatus::kOk;
}
}  // namespace detail

/// Walks the blocks in [begin, end) (a range the caller has bounded by the
/// buffer: the version-1 body's end and the CRC's offset). Lists known and
/// unknown optional blocks alike; the first failure is returned.
inline TableStatus parse_table_blocks(const std::uint8_t* bytes, std::size_t begin, std::size_t end, BlockList& out) {
  out = BlockList{};
  if (bytes == nullptr || begin > end) return TableStatus::kBadBlock;
  std::size_t at = begin;
  for (std::size_t n = 0; n <= kMaxTableBlocks && at < end; ++n) {  // bounded
    if (n == kMaxTableBlocks) return TableStatus::kBadBlock;          // too many blocks
    BlockRef b;
    std::size_t next = end;
    const TableStatus st = detail::read_block(bytes, at, end, b, next);
    if (st != TableStatus::kOk) return st;
    for (std::size_t k = 0; k < out.count; ++k) {
      if (out.blocks[k].tag == b.tag) return TableStatus::kBadBlock;  // duplicate
    }
    out.blocks[out.count++] = b;
    at = next;
  }
  return out.count == 0u ? TableStatus::kBadBlock : TableStatus::kOk;
}

}  // namespace starcal::common
