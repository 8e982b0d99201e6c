// The temperature model in the runtime's own representation: one member of
// CoefficientTable (`thermal`), decoded from a table's thermal block
// (common/table_thermal_block.hpp) by thermal_decoder.hpp, and evaluated
// once per frame by frame_optics.hpp. order == 0: the table has none.
//
// Every parameter p (f, x0, y0, rx[9], ry[9]; thermal_model.hpp) follows
//   p(T) = p(T_ref) + d·(d1 + d·d2),  d = T_used - T_ref,
// with T_used the frame's temperature clamped to the usable range [lo, hi]
// (the calibrated range widened by kThermalMarginC). dp_lo <= 0 <= dp_hi
// bound the change d·(d1 + d·d2) over that range; the decoder proved the
// body's premises for every parameter value p(T_ref) + [dp_lo, dp_hi], and
// the frame's change is clamped into it, so that no rounding can leave the
// range the corrector's analysis covers (and at T_ref the change is exactly
// zero: the table's own optics).
//
// Floating point: every field in the runtime scalar, evaluated in it.
// Fixed point (integers only): temperatures in Q16 °C, d1 and d2 in Q44,
// the change of a parameter in Q24 (thermal_delta_q24), its bounds in the
// parameter's runtime Q (f, x0, y0 Q16; rx, ry Q20). Range analysis, with
// the block's limits |d| <= 205 °C (span <= 200 °C plus the margins),
// |d1| <= 64 px/°C, |d2| <= 1/16 px/°C²: d (Q16) < 2^24, d1 < 2^50,
// d2 < 2^40, d² (Q16) < 2^32. Each product is split so that it stays in
// 64 bits: d = dh·2^12 + dl with |dh|, dl < 2^12 gives dh·d1, dl·d1 < 2^62;
// d² = eh·2^16 + el with eh, el < 2^16 gives eh·d2, el·d2 < 2^56. The
// change stays below 2^14 px (Q24 < 2^38). Resolution: 2^-44 px/°C in the
// coefficients, and at most 2 units of Q24 (1.2e-7 px) in the sum.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "starcal/common/thermal_model.hpp"
#include "starcal/flight/fixed.hpp"

namespace starcal::flight {

inline constexpr std::size_t kThermalParams = common::kThermalParams;

template <typename T>
struct ThermalTable {
  std::int32_t order = 0;  ///< 0: no thermal block
  T reference{};           ///< °C
  T lo{}, hi{};            ///< usable range, °C (calibrated range and margin)
  T d1[kThermalParams]{}, d2[kThermalParams]{};
  T dp_lo[kThermalParams]{}, dp_hi[kThermalParams]{};  ///< bounds of each change over [lo, hi]
};

struct FixedThermalTable {
  static constexpr std::int32_t kQTemp = 16;
  static constexpr std::int32_t kQD = 44;
  static constexpr std::int32_t kQDelta = 24;
  std::int32_t order = 0;
  std::int32_t reference = 0, lo = 0, hi = 0;  ///< Q16 °C
  std::int64_t d1[kThermalParams]{}, d2[kThermalParams]{};          ///< Q44
  std::int32_t dp_lo[kThermalParams]{}, dp_hi[kThermalParams]{};    ///< runtime Q of the parameter
};

template <typename Scalar>
struct ThermalRepr {
  using Type = ThermalTable<Scalar>;
};
template <>
struct ThermalRepr<FixedPx> {
  using Type = FixedThermalTable;
};

namespace detail {

/// The change of a parameter at d (Q16 °C) in Q24, from d1, d2 in Q44 (range
/// analysis above). The one integer evaluation: the decoder's checks (for
/// every runtime) and the fixed-point frame both use it.
constexpr std::int64_t thermal_delta_q24(std::int64_t d_q16, std::int64_t d1_q44, std::int64_t d2_q44) {
  // d·d1 / 2^36 (Q16·Q44 -> Q24)
  const std::int64_t dh = d_q16 >> 12, dl = d_q16 & 4095;
  const std::int64_t lin = fx::round_shift(dh * d1_q44, 24) + fx::round_shift(dl * d1_q44, 36);
  // d²·d2 / 2^36 with d² in Q16
  const std::int64_t dd = fx::round_shift(d_q16 * d_q16, 16);
  const std::int64_t eh = dd >> 16, el = dd & 65535;
  const std::int64_t quad = fx::round_shift(eh * d2_q44, 20) + fx::round_shift(el * d2_q44, 36);
  return lin + quad;
}

/// Fractional bits of parameter k in the fixed-point runtime (f, x0, y0 are
/// pixel values, Q16; rx, ry coefficients, Q20).
constexpr std::int32_t thermal_param_q(std::size_t k) { return k < common::thp::kRx ? 16 : 20; }

/// The member list both representations share (same names, other types).
template <typename Thermal, typename Visitor>
void thermal_members(const Thermal& c, Visitor&& v) {
  const std::size_t n = c.order == 0 ? 0u : kThermalParams;
  v(c.order);
  v(c.reference);
  v(c.lo);
  v(c.hi);
  v(c.d1, n, kThermalParams);
  v(c.d2, n, kThermalParams);
  v(c.dp_lo, n, kThermalParams);
  v(c.dp_hi, n, kThermalParams);
}
}  // namespace detail

/// Every member of a temperature model, in declaration order (the
/// visitor protocol of for_each_member in coefficient_table.hpp); the
/// coefficient arrays are in use only when the table has a model.
template <typename T, typename Visitor>
void for_each_member(const ThermalTable<T>& c, Visitor&& v) {
  detail::thermal_members(c, v);
}
template <typename Visitor>
void for_each_member(const FixedThermalTable& c, Visitor&& v) {
  detail::thermal_members(c, v);
}

}  // namespace starcal::flight
