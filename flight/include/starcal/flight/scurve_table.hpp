// The pixel-phase (S-curve) correction in the runtime's own representation:
// one member of CoefficientTable (`scurve`), decoded from a table's S-curve
// block (common/table_scurve_block.hpp) by table_decoder.hpp and applied by
// scurve_corrector.hpp. bins == 0: the table has no S-curve block.
//
// Floating point (double, float): the model's periodic linear interpolation
// (common/scurve_model.hpp) rewritten at load, exactly in real arithmetic,
// as one straight line in the phase p per bin k, with the field dependence
// folded in:
//   c = (a0[k] + a1[k]·d2) + (b0[k] + b1[k]·d2)·p,    d2 = (x-cx)² + (y-cy)²
//   a0 = base[k] - k·Δbase,  a1 = (slope[k] - k·Δslope)·inv_radius2,
//   b0 = bins·Δbase,         b1 = bins·Δslope·inv_radius2,
//   Δ = value[(k+1) mod bins] - value[k],
// so that a star costs one floor, one conversion and four multiply-adds per
// axis. Entry k = bins repeats bin bins-1: a phase that rounds up to 1.0
// (a centroid just below an integer) lands there and gets T[0], as the
// model's clamp gives.
//
// Fixed point (FixedPx): the model's form itself, in integers (range
// analysis in scurve_corrector.hpp): base Q30, slope Q24, centre Q16,
// inv_radius2 as m·2^-shift with a 25-bit m; entry bins repeats entry 0, so
// that the interpolation needs no modulo.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/scurve_model.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/stored_number.hpp"

namespace starcal::flight {

inline constexpr std::size_t kScurveEntries = common::kScurveMaxBins + 1u;

template <typename T>
struct ScurveTable {
  std::int32_t bins = 0;  ///< 0: no S-curve
  T bins_t{};             ///< bins as T
  T centre_x{}, centre_y{};
  T xa0[kScurveEntries]{}, xa1[kScurveEntries]{}, xb0[kScurveEntries]{}, xb1[kScurveEntries]{};
  T ya0[kScurveEntries]{}, ya1[kScurveEntries]{}, yb0[kScurveEntries]{}, yb1[kScurveEntries]{};
};

struct FixedScurveTable {
  static constexpr std::int32_t kQBase = 30;
  static constexpr std::int32_t kQSlope = 24;
  static constexpr std::int32_t kQRho2 = 26;
  static constexpr int kMulBitsInvRadius2 = 25;
  static constexpr std::int32_t kQD2 = 8;  ///< the squared distance from the centre, px²
  /// rho2 = d2·inv_radius2 is rounded from Q(kQD2 + shift) to Q26 by shift - kShiftRho2.
  static constexpr std::int32_t kShiftRho2 = kQRho2 - kQD2;
  /// inv_radius2's accepted shifts: the rounding above by at least 1 bit,
  /// and inv_radius2 >= 2^-40 (a kMulBitsInvRadius2-bit m, at least 2^24, times 2^-64).
  static constexpr std::int32_t kMinShiftInvRadius2 = kShiftRho2 + 1;
  static constexpr std::int32_t kMaxShiftInvRadius2 = 64;
  static_assert(kMaxShiftInvRadius2 - (kMulBitsInvRadius2 - 1) == 40 && kMinShiftInvRadius2 - kShiftRho2 == 1,
                "2^-40 <= inv_radius2, and a rounding of 1..62 bits");
  std::int32_t bins = 0;  ///< 0: no S-curve
  std::int32_t centre_x = 0, centre_y = 0;  ///< Q16
  detail::ScaledMul inv_radius2{};
  std::int32_t x_base[kScurveEntries]{}, x_slope[kScurveEntries]{};
  std::int32_t y_base[kScurveEntries]{}, y_slope[kScurveEntries]{};
};

template <typename Scalar>
struct ScurveRepr {
  using Type = ScurveTable<Scalar>;
};
template <>
struct ScurveRepr<FixedPx> {
  using Type = FixedScurveTable;
};

/// Entries in use of an S-curve with `bins` bins (bins + 1; none without one).
inline std::size_t scurve_used_entries(std::int32_t bins) {
  return (bins > 0 && static_cast<std::size_t>(bins) < kScurveEntries) ? static_cast<std::size_t>(bins) + 1u : 0u;
}

/// Every member in declaration order, with its used count and capacity (the
/// visitor protocol of for_each_member in coefficient_table.hpp).
template <typename T, typename Visitor>
void for_each_member(const ScurveTable<T>& c, Visitor&& v) {
  const std::size_t n = scurve_used_entries(c.bins);
  v(c.bins);
  v(c.bins_t);
  v(c.centre_x);
  v(c.centre_y);
  v(c.xa0, n, kScurveEntries);
  v(c.xa1, n, kScurveEntries);
  v(c.xb0, n, kScurveEntries);
  v(c.xb1, n, kScurveEntries);
  v(c.ya0, n, kScurveEntries);
  v(c.ya1, n, kScurveEntries);
  v(c.yb0, n, kScurveEntries);
  v(c.yb1, n, kScurveEntries);
}

template <typename Visitor>
void for_each_member(const FixedScurveTable& c, Visitor&& v) {
  const std::size_t n = scurve_used_entries(c.bins);
  v(c.bins);
  v(c.centre_x);
  v(c.centre_y);
  v(c.inv_radius2);
  v(c.x_base, n, kScurveEntries);
  v(c.x_slope, n, kScurveEntries);
  v(c.y_base, n, kScurveEntries);
  v(c.y_slope, n, kScurveEntries);
}

}  // namespace starcal::flight
