// Per-cell flag bits of the zone mesh, as the packed table stores them (one
// byte per cell). The ground fitter sets them, the flight decoder checks that
// no other bit is set and the corrector drops the bilinear term of a disabled
// cell, so both sides must read the same bits.
#pragma once

#include <cstdint>

namespace starcal::common {

/// Per-cell flags (bit set). Also the values the packed table stores.
enum CellFlag : std::uint8_t {
  kCellSynthesizedCorner = 1u << 0,  ///< a corner node was missing and synthesised from the model
  kCellDisabled = 1u << 1,           ///< no bilinear term: the polynomial alone applies
};

/// Every bit a table may set; a table with any other bit is refused.
inline constexpr std::uint8_t kCellFlagsKnown = kCellSynthesizedCorner | kCellDisabled;

}  // namespace starcal::common
