// Decoding and validating a table's thermal block
// (common/table_thermal_block.hpp) into CoefficientTable::thermal. Called by
// decode_table (table_decoder.hpp) after the body's plausibility checks.
// Checks, in order:
//   payload length != 8 + 45·w, order not 1 or 2                   -> kBadBlock
//   reserved bytes != 0, Q bytes != 0 (f64/f32) or > kMaxQ (fixed)  -> kReservedNonZero
//   any scalar NaN or infinite                                      -> kNonFinite
//   |temperature| > kThermalMaxAbsC, not lo <= ref <= hi, hi - lo >
//   kThermalMaxSpanC, |d1| > kThermalMaxD1, |d2| > kThermalMaxD2,
//   order 1 with a non-zero d2                                      -> kOutOfRange
//   at any temperature of the usable range [lo - margin, hi + margin]:
//   f outside [1.5·max(W, H), 32767] px, (x0, y0) outside the box
//   [-W/4, 1.25W] x [-H/4, 1.25H], |rx|, |ry| > 256 px (the premises of
//   load_premises.hpp, in Q24), or the total
//   correction bound of table_plausibility.hpp, taken with each
//   coefficient's largest magnitude over the range, above its cap  -> kOutOfRange
// Each parameter is bounded over the range exactly: a quadratic in T has its
// extremes at the ends of the range or at its vertex. Every check reads the
// stored numbers in integers (thermal_delta_q24), so that double, float and
// fixed point accept the same blocks, and the fixed-point runtime loads
// without floating point.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "starcal/common/status.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/common/table_thermal_block.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/load_premises.hpp"
#include "starcal/flight/stored_number.hpp"
#include "starcal/flight/table_plausibility.hpp"
#include "starcal/flight/thermal_table.hpp"

namespace starcal::flight {

namespace detail {

using common::TableStatus;

/// The block's scalars, by thermal index.
struct ThermalScalars {
  const std::uint8_t* payload;
  StoredRun run;  ///< from the payload's first scalar
  std::uint8_t q[3];
  StoredNumber operator()(std::size_t k) const {
    return run.at(k, q[static_cast<std::size_t>(common::thermal_q_class(k))]);
  }
};

/// The model in the canonical integer forms of the checks.
struct ThermalCanonical {
  std::int32_t order = 0;
  std::int64_t reference = 0, lo = 0, hi = 0;  ///< Q16 °C, lo/hi widened by the margin
  std::int64_t d1[kThermalParams]{}, d2[kThermalParams]{};  ///< Q44
  std::int64_t p_lo[kThermalParams]{}, p_hi[kThermalParams]{};    ///< each parameter's bounds, Q24 px
  std::int64_t dp_lo[kThermalParams]{}, dp_hi[kThermalParams]{};  ///< bounds of its change, Q24 px
};

/// Sizes, reserved bytes, Q bytes and finiteness.
inline TableStatus thermal_structure(const std::uint8_t* bytes, const common::BlockRef& b,
                                     const common::TableHeader& h, ThermalScalars& s, std::int32_t& order) {
  namespace thb = common::thb;
  s.payload = bytes + b.payload_offset;
  s.run = StoredRun{s.payload + thb::kScalars, static_cast<common::ScalarKind>(h.kind), h.geometry.width};
  if (b.length != common::thermal_payload_size(s.run.width)) return TableStatus::kBadBlock;
  order = common::get_u8(s.payload + thb::kOrder);
  if (order != 1 && order != 2) return TableStatus::kBadBlock;
  if (common::get_u32(s.payload + thb::kReserved) != 0u) return TableStatus::kReservedNonZero;
  const bool is_fixed = s.run.kind == common::ScalarKind::kFixed;
  for (std::size_t c = 0; c < 3u; ++c) {
    s.q[c] = common::get_u8(s.payload + common::thermal_q_offset(static_cast<common::ThermalQClass>(c)));
    if (is_fixed ? (s.q[c] > common::kMaxQ) : (s.q[c] != 0u)) return TableStatus::kReservedNonZero;
  }
  for (std::size_t k = 0; k < thb::kCount; ++k) {
    if (!s(k).finite) return TableStatus::kNonFinite;
  }
  return TableStatus::kOk;
}

/// Temperatures and coefficients in Q16 / Q44, within the block's limits.
inline TableStatus thermal_canonical(const ThermalScalars& s, std::int32_t order, ThermalCanonical& c) {
  namespace thb = common::thb;
  constexpr std::int64_t kOneC = 65536;
  const std::int64_t max_t = static_cast<std::int64_t>(common::kThermalMaxAbsC) * kOneC;
  std::int64_t t[3] = {0, 0, 0};
  for (std::size_t k = 0; k < 3u; ++k) {
    if (!number_to_fixed_raw(s(thb::kReference + k), 16, max_t, t[k])) return TableStatus::kOutOfRange;
  }
  if (!(t[1] <= t[0] && t[0] <= t[2])) return TableStatus::kOutOfRange;
  if (t[2] - t[1] > static_cast<std::int64_t>(common::kThermalMaxSpanC) * kOneC) return TableStatus::kOutOfRange;
  const std::int64_t margin = static_cast<std::int64_t>(common::kThermalMarginC * 65536.0);
  c.order = order;
  c.reference = t[0];
  c.lo = t[1] - margin;
  c.hi = t[2] + margin;
  const std::int64_t max_d1 = static_cast<std::int64_t>(common::kThermalMaxD1) * fx::pow2(44);
  const std::int64_t max_d2 = fx::pow2(40);  // kThermalMaxD2 = 2^-4
  static_assert(common::kThermalMaxD2 == 0.0625, "d2 limit in Q44");
  for (std::size_t k = 0; k < kThermalParams; ++k) {
    const StoredNumber n2 = s(thb::kD2 + k);
    if (!number_to_fixed_raw(s(thb::kD1 + k), 44, max_d1, c.d1[k])) return TableStatus::kOutOfRange;
    if (!number_to_fixed_raw(n2, 44, max_d2, c.d2[k])) return TableStatus::kOutOfRange;
    if (order == 1 && n2.mant != 0) return TableStatus::kOutOfRange;
  }
  return TableStatus::kOk;
}

/// Bounds of the change of parameter k over the usable range, in Q24: the
/// ends, and the vertex of a quadratic inside (both contain 0: T_ref is in
/// the range).
inline void thermal_bound_change(const ThermalCanonical& c, std::size_t k, std::int64_t& lo, std::int64_t& hi) {
  std::int64_t d[3] = {c.lo - c.reference, c.hi - c.reference, 0};
  if (c.d2[k] != 0) {
    // -d1 / (2·d2) in Q16: d1·2^15 would overflow, so the quotient first
    // (|d1 / d2| <= 2^50) and the remainder's share after.
    const std::int64_t q = c.d1[k] / c.d2[k], r = c.d1[k] % c.d2[k];
    const std::int64_t lim = fx::pow2(24);  // beyond the range either way
    const std::int64_t v = (q > lim || q < -lim) ? (q > 0 ? -lim : lim) : -(q * 32768 + (r * 32768) / c.d2[k]);
    d[2] = fx::clamp_i64(v, d[0], d[1]);
  }
  lo = hi = 0;
  for (std::size_t j = 0; j < 3u; ++j) {
    const std::int64_t p = thermal_delta_q24(d[j], c.d1[k], c.d2[k]);
    lo = p < lo ? p : lo;
    hi = p > hi ? p : hi;
  }
  // Widened by the integer evaluation's rounding (2 units) and twice that
  // again, so that the interval holds the exact change as well: the floating
  // runtimes clamp their own evaluation into it.
  lo -= 4;
  hi += 4;
}

/// The body's premises at every usable temperature (see the header comment).
inline TableStatus thermal_check_range(const std::uint8_t* bytes, const common::TableHeader& h, ThermalCanonical& c) {
  namespace thp = common::thp;
  constexpr int kQ = 24;  // the parameters' bounds p_lo, p_hi
  const plausibility::StoredTable v{bytes, &h};
  const std::size_t index[3] = {common::sc::kF, common::sc::kX0, common::sc::kY0};
  std::int64_t abs_r[18] = {};
  for (std::size_t k = 0; k < kThermalParams; ++k) {
    std::int64_t base = 0;
    const bool ok = k < thp::kRx ? v.px(index[k], base)
                                 : v.coef(k < thp::kRy ? common::sc::kRx + (k - thp::kRx) : common::sc::kRy + (k - thp::kRy), base);
    if (!ok) return TableStatus::kOutOfRange;
    thermal_bound_change(c, k, c.dp_lo[k], c.dp_hi[k]);
    c.p_lo[k] = base * fx::pow2(kQ - thermal_param_q(k)) + c.dp_lo[k];
    c.p_hi[k] = base * fx::pow2(kQ - thermal_param_q(k)) + c.dp_hi[k];
    if (k >= thp::kRx) {
      const std::int64_t m = (-c.p_lo[k] > c.p_hi[k] ? -c.p_lo[k] : c.p_hi[k]);
      if (m > premise::kPolyCoefMaxPx * fx::pow2(kQ)) return TableStatus::kOutOfRange;
      abs_r[k - thp::kRx] = fx::round_shift(m, 4);  // Q20, rounded up at most half an LSB: still a bound
    }
  }
  const std::int64_t W = h.detector_width, H = h.detector_height;
  const std::int64_t maxdim = W > H ? W : H;
  if (c.p_lo[thp::kF] < premise::kFocalMin.in_q(maxdim, kQ) || c.p_hi[thp::kF] > premise::kFocalMaxPx * fx::pow2(kQ)) {
    return TableStatus::kOutOfRange;
  }
  if (c.p_lo[thp::kX0] < premise::kBoxLo.in_q(W, kQ) || c.p_hi[thp::kX0] > premise::kBoxHi.in_q(W, kQ)) {
    return TableStatus::kOutOfRange;
  }
  if (c.p_lo[thp::kY0] < premise::kBoxLo.in_q(H, kQ) || c.p_hi[thp::kY0] > premise::kBoxHi.in_q(H, kQ)) {
    return TableStatus::kOutOfRange;
  }
  return plausibility::check_correction_bound(v, abs_r);
}

/// v (exact in double) as T, rounded up (lower end) or down (upper end).
template <typename T>
T thermal_end_in(double v, bool lower) {
  T r = static_cast<T>(v);
  const double back = static_cast<double>(r);
  if (lower && back < v) r = std::nextafter(r, std::numeric_limits<T>::infinity());
  if (!lower && back > v) r = std::nextafter(r, -std::numeric_limits<T>::infinity());
  return r;
}

/// The runtime form: floating runtimes in their scalar.
template <typename T>
void thermal_store(const ThermalScalars& s, const ThermalCanonical& c, ThermalTable<T>& out) {
  namespace thb = common::thb;
  constexpr double kQ16 = 1.0 / 65536.0, kQ24 = 1.0 / 16777216.0;
  out.reference = static_cast<T>(static_cast<double>(c.reference) * kQ16);
  // The usable range's ends rounded inwards to T (exact in double; float
  // holds them exactly below 256 °C): for a temperature t in T, t < lo (t >
  // hi) then holds exactly when it does for the Q16 ends, so that every
  // runtime sets the outside-calibration bit at the same temperatures.
  out.lo = thermal_end_in<T>(static_cast<double>(c.lo) * kQ16, true);
  out.hi = thermal_end_in<T>(static_cast<double>(c.hi) * kQ16, false);
  for (std::size_t k = 0; k < kThermalParams; ++k) {
    out.d1[k] = static_cast<T>(number_to_double(s(thb::kD1 + k)));
    out.d2[k] = static_cast<T>(number_to_double(s(thb::kD2 + k)));
    out.dp_lo[k] = static_cast<T>(static_cast<double>(c.dp_lo[k]) * kQ24);
    out.dp_hi[k] = static_cast<T>(static_cast<double>(c.dp_hi[k]) * kQ24);
  }
  out.order = c.order;
}

/// The runtime form: fixed point, the canonical integers themselves.
inline void thermal_store(const ThermalScalars&, const ThermalCanonical& c, FixedThermalTable& out) {
  out.reference = static_cast<std::int32_t>(c.reference);
  out.lo = static_cast<std::int32_t>(c.lo);
  out.hi = static_cast<std::int32_t>(c.hi);
  for (std::size_t k = 0; k < kThermalParams; ++k) {
    const std::int32_t sh = 24 - thermal_param_q(k);
    out.d1[k] = c.d1[k];
    out.d2[k] = c.d2[k];
    // Inward rounding: the clamp never leaves the checked interval.
    out.dp_lo[k] = static_cast<std::int32_t>(-((-c.dp_lo[k]) >> sh));
    out.dp_hi[k] = static_cast<std::int32_t>(c.dp_hi[k] >> sh);
  }
  out.order = c.order;
}

/// Decodes the thermal block b of a table whose body t holds (header h,
/// plausibility already checked). On failure t.thermal.order stays 0.
template <typename Table>
common::TableStatus decode_thermal_block(const std::uint8_t* bytes, const common::BlockRef& b,
                                         const common::TableHeader& h, Table& t) {
  using common::TableStatus;
  t.thermal.order = 0;
  ThermalScalars s{};
  std::int32_t order = 0;
  TableStatus st = thermal_structure(bytes, b, h, s, order);
  if (st != TableStatus::kOk) return st;
  ThermalCanonical c{};
  st = thermal_canonical(s, order, c);
  if (st != TableStatus::kOk) return st;
  st = thermal_check_range(bytes, h, c);
  if (st != TableStatus::kOk) return st;
  thermal_store(s, c, t.thermal);
  return TableStatus::kOk;
}

}  // namespace detail

}  // namespace starcal::flight
