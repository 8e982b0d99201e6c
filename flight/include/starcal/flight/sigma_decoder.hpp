// Decoding and validating a table's star-weight block
// (common/table_sigma_block.hpp) into CoefficientTable::sigma. Called by
// decode_table (table_decoder.hpp) after the other blocks. Checks: payload
// length or cell count not the table's -> kBadBlock; reserved word != 0 ->
// kReservedNonZero; a σ of 0 -> kOutOfRange. Integers only: every runtime
// accepts the same blocks and stores the same σ.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_sigma_block.hpp"
#include "starcal/flight/sigma_table.hpp"

namespace starcal::flight {

namespace detail {

/// A stored σ (u16, 2^-8 arcsec) in the runtime's representation; the
/// fixed-point runtime in integers only (no floating point at load).
template <typename S, bool kFixed>
S sigma_from_raw(std::uint16_t raw) {
  if constexpr (kFixed) {
    return static_cast<S>(static_cast<std::int32_t>(raw) * 256);  // Q16 arcsec
  } else {
    return static_cast<S>(static_cast<S>(raw) * static_cast<S>(1.0 / 256.0));  // exact: 16 bits times 2^-8
  }
}

/// Resets t.sigma, then decodes the star-weight block of `blocks` when the
/// table has one. On failure t.sigma.cells stays 0.
template <typename Table>
common::TableStatus decode_sigma_block(const std::uint8_t* bytes, const common::BlockList& blocks, Table& t) {
  using common::TableStatus;
  using S = typename SigmaRepr<typename Table::RuntimeScalar>::Type;
  t.sigma.cells = 0;
  const common::BlockRef* b = blocks.find(common::BlockTag::kStarSigma);
  if (b == nullptr) return TableStatus::kOk;
  const std::size_t cells = static_cast<std::size_t>(t.info.nx - 1) * static_cast<std::size_t>(t.info.ny - 1);
  if (cells > Table::kMaxCells) return TableStatus::kExceedsCapacity;  // decode_fields bounded nx, ny already
  const TableStatus st = common::check_sigma_block(bytes, *b, cells);
  if (st != TableStatus::kOk) return st;
  const std::uint8_t* p = bytes + b->payload_offset + common::sigma_blk::kValues;
  constexpr bool kFixed = SigmaRepr<typename Table::RuntimeScalar>::kFixed;
  for (std::size_t c = 0; c < 2u * cells; ++c) {  // bounded by 2·kMaxCells
    t.sigma.xy[c] = detail::sigma_from_raw<S, kFixed>(common::get_u16(p + 2u * c));
  }
  t.sigma.cells = static_cast<std::int32_t>(cells);
  return TableStatus::kOk;
}

}  // namespace detail

}  // namespace starcal::flight
