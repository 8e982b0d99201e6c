// The per-frame optics: the table's temperature model evaluated once at the
// frame's temperature, so that each star pays nothing for it beyond reading
// f, x0, y0 and the polynomial from the frame instead of the table.
//
//   FrameOptics<double> optics;
//   optics_at(table, t_c, optics);             // once per frame
//   correct_star(table, optics, x, y);         // per star (corrector.hpp)
//
// optics_at returns
//   kOk          optics holds the optics at t_c (at the nearest end of the
//                usable range [lo_c - margin, hi_c + margin] when t_c lies
//                beyond it: then optics.status is
//                kStarTemperatureOutsideCalibration and every star corrected
//                with them carries that bit);
//   kNonFinite   t_c NaN or infinite: optics unchanged (the previous
//                temperature stays in force).
// A table without a thermal block gives its own optics at every temperature
// and no bit. The optics record which load of a table it was made from (the
// table's load_id, new at every decode, and its CRC): a star corrected
// against another table, against the same slot reloaded (even with the same
// bytes, or with another table whose CRC collides), or with optics never
// made, gets the zero vector and kStarNoTable. Make them again after
// every activation.
//
// Temperatures: °C in the runtime scalar (double, float); the fixed-point
// runtime takes °C in Q16 (FixedPx raw, no floating point anywhere), and
// cannot be given a non-finite one.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "starcal/common/status.hpp"
#include "starcal/common/thermal_model.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/stored_number.hpp"
#include "starcal/flight/thermal_table.hpp"

namespace starcal::flight {

/// The optics of one frame, member for member as in CoefficientTable (the
/// corrector reads either through the same names).
template <typename Scalar>
struct FrameOptics {
  using Repr = TableRepr<Scalar>;
  typename Repr::Px f{}, x0{}, y0{};
  typename Repr::Mul inv_f{};
  typename Repr::Px f_sq{};  ///< float/double only
  typename Repr::Coef rx[9]{}, ry[9]{};
  common::StarStatus status = common::kStarOk;  ///< OR'ed into every star
  std::uint8_t ready = 0;                       ///< 1 once made by optics_at
  std::uint16_t table_load = 0;                 ///< the load it was made from (TableInfo::load_id)
  std::uint32_t table_crc = 0;                  ///< the CRC of that table
};

namespace detail {

/// Whether optics o were made from this load of table t (one compare per star,
/// or per batch): the load identity, not the content, so that optics kept
/// across a reload never corrects a table it was not made from.
template <typename Scalar, std::size_t NX, std::size_t NY>
inline bool optics_match(const CoefficientTable<Scalar, NX, NY>& t, const FrameOptics<Scalar>& o) {
  return o.ready != 0u && o.table_load == t.info.load_id && o.table_crc == t.info.stored_crc;
}

/// Copies the table's own optics (the thermal model's base values).
template <typename Scalar, std::size_t NX, std::size_t NY>
inline void optics_base(const CoefficientTable<Scalar, NX, NY>& t, FrameOptics<Scalar>& o) {
  o.f = t.f;
  o.x0 = t.x0;
  o.y0 = t.y0;
  o.inv_f = t.inv_f;
  o.f_sq = t.f_sq;
  for (std::size_t k = 0; k < 9u; ++k) {
    o.rx[k] = t.rx[k];
    o.ry[k] = t.ry[k];
  }
}

/// The optics' parameter array slots, in thermal_model.hpp's order.
template <typename P, typename C>
inline void optics_slots(P& f, P& x0, P& y0, C* rx, C* ry, P* (&px)[3], C* (&coef)[18]) {
  px[0] = &f;
  px[1] = &x0;
  px[2] = &y0;
  for (std::size_t k = 0; k < 9u; ++k) {
    coef[k] = rx + k;
    coef[9u + k] = ry + k;
  }
}

/// Marks the optics as made from this load of table t (optics_match).
template <typename Scalar, std::size_t NX, std::size_t NY>
inline void optics_seal(const CoefficientTable<Scalar, NX, NY>& t, FrameOptics<Scalar>& o) {
  o.ready = 1u;
  o.table_load = t.info.load_id;
  o.table_crc = t.info.stored_crc;
}

}  // namespace detail

/// Floating runtimes: the optics at t_c (°C), evaluated in T.
template <typename T, std::size_t NX, std::size_t NY, typename = std::enable_if_t<std::is_floating_point<T>::value>>
inline common::TableStatus optics_at(const CoefficientTable<T, NX, NY>& t, T t_c, FrameOptics<T>& o) {
  if (!std::isfinite(t_c)) return common::TableStatus::kNonFinite;
  FrameOptics<T> n;
  detail::optics_base(t, n);
  const auto& m = t.thermal;
  if (m.order != 0) {
    const bool outside = t_c < m.lo || t_c > m.hi;
    const T used = t_c < m.lo ? m.lo : (t_c > m.hi ? m.hi : t_c);
    const T d = used - m.reference;
    T* px[3];
    T* coef[18];
    detail::optics_slots(n.f, n.x0, n.y0, n.rx, n.ry, px, coef);
    for (std::size_t k = 0; k < kThermalParams; ++k) {
      T c = d * (m.d1[k] + d * m.d2[k]);
      c = c < m.dp_lo[k] ? m.dp_lo[k] : (c > m.dp_hi[k] ? m.dp_hi[k] : c);  // the decoder's bounds
      T& p = k < 3u ? *px[k] : *coef[k - 3u];
      p = p + c;
    }
    n.f_sq = n.f * n.f;
    n.inv_f = T(1) / n.f;
    n.status = outside ? common::kStarTemperatureOutsideCalibration : common::kStarOk;
  }
  detail::optics_seal(t, n);
  o = n;
  return common::TableStatus::kOk;
}

/// Fixed point: the optics at t_q16 (°C in Q16), in integers only
/// (thermal_table.hpp's range analysis).
template <std::size_t NX, std::size_t NY>
inline common::TableStatus optics_at(const CoefficientTable<FixedPx, NX, NY>& t, FixedPx t_q16,
                                     FrameOptics<FixedPx>& o) {
  FrameOptics<FixedPx> n;
  detail::optics_base(t, n);
  const FixedThermalTable& m = t.thermal;
  if (m.order != 0) {
    const std::int32_t tc = t_q16.raw();
    const bool outside = tc < m.lo || tc > m.hi;
    const std::int64_t d = static_cast<std::int64_t>(tc < m.lo ? m.lo : (tc > m.hi ? m.hi : tc)) - m.reference;
    std::int32_t* px[3];
    std::int32_t* coef[18];
    detail::optics_slots(n.f, n.x0, n.y0, n.rx, n.ry, px, coef);
    for (std::size_t k = 0; k < kThermalParams; ++k) {
      const std::int64_t c =
          fx::round_shift(detail::thermal_delta_q24(d, m.d1[k], m.d2[k]), 24 - detail::thermal_param_q(k));
      std::int32_t& p = k < 3u ? *px[k] : *coef[k - 3u];
      p = static_cast<std::int32_t>(p + fx::clamp_i64(c, m.dp_lo[k], m.dp_hi[k]));  // the decoder's bounds
    }
    // 1/f as the decoder derives it (table_decoder.hpp); f stays within the
    // checked [1.5·max(W, H), 32767] px, so the shift stays in range.
    if (!detail::fixed_inv_f(n.f, n.inv_f)) return common::TableStatus::kOutOfRange;
    n.status = outside ? common::kStarTemperatureOutsideCalibration : common::kStarOk;
  }
  detail::optics_seal(t, n);
  o = n;
  return common::TableStatus::kOk;
}

}  // namespace starcal::flight
