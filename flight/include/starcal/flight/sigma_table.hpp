// The star weights in the runtime's own representation: one member of
// CoefficientTable (`sigma`), decoded from a table's star-weight block
// (common/table_sigma_block.hpp) by sigma_decoder.hpp and read per star by
// weighted_corrector.hpp. cells == 0: the table has none.
//
// One σ pair per cell, per axis, in arcsec: double and float hold the value
// itself (stored raw·2^-8, exact in either type); fixed point holds it in
// Q16 arcsec (raw·2^8, exact). So the three runtimes return the same σ.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/flight/fixed.hpp"

namespace starcal::flight {

/// The type a runtime returns a σ in: arcsec in double / float; Q16 arcsec
/// (std::int32_t) in fixed point.
template <typename Scalar>
struct SigmaRepr {
  using Type = Scalar;
  static constexpr bool kFixed = false;
};
template <>
struct SigmaRepr<FixedPx> {
  using Type = std::int32_t;
  static constexpr bool kFixed = true;
  static constexpr std::int32_t kQ = 16;  ///< σ = raw·2^-16 arcsec
};

template <typename S, std::size_t MaxCells>
struct SigmaTable {
  std::int32_t cells = 0;       ///< 0: no star-weight block
  S xy[2u * MaxCells]{};        ///< cell c: xy[2c] = σx, xy[2c + 1] = σy
};

/// Every member, in declaration order (the visitor protocol of
/// for_each_member in coefficient_table.hpp): the scrub covers the σ in use.
template <typename S, std::size_t MaxCells, typename Visitor>
void for_each_member(const SigmaTable<S, MaxCells>& s, Visitor&& v) {
  const std::size_t used = s.cells > 0 && static_cast<std::size_t>(s.cells) <= MaxCells
                               ? 2u * static_cast<std::size_t>(s.cells)
                               : 0u;
  v(s.cells);
  v(s.xy, used, 2u * MaxCells);
}

}  // namespace starcal::flight
