// Applying the pixel-phase (S-curve) correction to a measured centroid, the
// first step of the correction (corrector.hpp calls it before the cell
// lookup, the polynomial and the zone term). The model and its reference
// evaluation are common/scurve_model.hpp; the runtime forms are in
// scurve_table.hpp. Precondition (the corrector ensures it): the centroid is
// finite and on the detector, so that its correction stays within
// kScurveMaxCorrectionPx (checked at load) and every index is in range.
//
// ---------------------------------------------------------------------------
// Fixed-point range analysis (FixedPx = Q16; premises checked at load):
//   premises: the centroid on the detector (W, H <= 8192), the centre in the
//   clamp box, max rho2 over the detector <= 16, |slope| <= 64 px,
//   inv_radius2 = m·2^-shift with m < 2^25 and 19 <= shift <= 64,
//   |base| + |slope|·max rho2 <= 1 px.
//   dx, dy (Q16): |dx| < 1.25·8192 + 0.5 px < 2^13.33 -> raw < 2^29.33.
//   d2 = dx² + dy² (Q32) < 2^59.7; rounded to Q8: < 2^35.7.
//   rho2 (Q26) = d2·m >> (shift - 18): product < 2^60.7; rho2 <= 16 -> < 2^30.
//   phase p (Q16) = x mod 1 (the low 16 bits); p·bins < 2^22 -> bin k and
//   the fraction u (Q16) within it, k <= bins - 1, k + 1 <= bins (the
//   repeated entry: no modulo).
//   T = base (Q30) + slope (Q24)·rho2 (Q26) >> 20: product < 2^60, |T| <= 1 px.
//   c = T0 + (T1 - T0)·u >> 16: |T1 - T0| <= 2 px = 2^31 raw, ·u < 2^47.
//   x' = x + c >> 14 (Q16): |c| <= 1 px, the sum stays within the clamp box.
// Resolution: Q30 / Q26 intermediate terms (1e-9 px), one Q16 rounding of
// the correction (7.6e-6 px, about 0.0005″ at f = 3000 px). Measured against
// double: tests/flight/test_precision.cpp.
// ---------------------------------------------------------------------------
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "starcal/flight/config.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/scurve_table.hpp"

namespace starcal::flight {

namespace detail {

/// One axis (floating point): the correction for coordinate a at d2.
template <typename T>
STARCAL_HOT_INLINE T scurve_axis(const T* a0, const T* a1, const T* b0, const T* b1, T bins, T a, T d2) {
  const T p = a - std::floor(a);
  const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(p * bins);  // 0..bins (p rounds up to 1.0 at most)
  return (a0[k] + a1[k] * d2) + (b0[k] + b1[k] * d2) * p;
}

/// One axis (fixed point, Q16 coordinate a, Q26 rho2): the correction in Q16.
STARCAL_HOT_INLINE std::int64_t scurve_axis_fixed(const std::int32_t* base, const std::int32_t* slope,
                                                  std::int32_t bins, std::int64_t a, std::int64_t rho2) {
  using fx::round_shift;
  const std::int64_t kq = (a & 0xFFFF) * bins;  // phase·bins, Q16
  const std::int64_t k = kq >> 16;
  const std::int64_t u = kq & 0xFFFF;
  const std::int64_t t0 = base[k] + round_shift(slope[k] * rho2, 20);  // Q30
  const std::int64_t t1 = base[k + 1] + round_shift(slope[k + 1] * rho2, 20);
  return round_shift(t0 + round_shift((t1 - t0) * u, 16), 14);
}

/// The S-curve step (double / float): (x, y) <- (x + c_x, y + c_y).
template <typename T>
STARCAL_HOT_INLINE void scurve_correct(const ScurveTable<T>& c, T& x, T& y) {
  const T dx = x - c.centre_x;
  const T dy = y - c.centre_y;
  const T d2 = dx * dx + dy * dy;
  const T cx = detail::scurve_axis(c.xa0, c.xa1, c.xb0, c.xb1, c.bins_t, x, d2);
  const T cy = detail::scurve_axis(c.ya0, c.ya1, c.yb0, c.yb1, c.bins_t, y, d2);
  x = x + cx;
  y = y + cy;
}

/// rho2 in Q26 for a Q16 point (see the range analysis above).
STARCAL_HOT_INLINE std::int64_t scurve_rho2_q26(std::int64_t cx, std::int64_t cy, const ScaledMul& inv_radius2,
                                                std::int64_t x, std::int64_t y) {
  const std::int64_t dx = x - cx;
  const std::int64_t dy = y - cy;
  using S = FixedScurveTable;
  const std::int64_t d2 = fx::round_shift(dx * dx + dy * dy, 2 * 16 - S::kQD2);  // Q32 -> Q8
  return fx::round_shift(d2 * inv_radius2.m, inv_radius2.shift - S::kShiftRho2);
}

STARCAL_HOT_INLINE std::int64_t scurve_rho2_fixed(const FixedScurveTable& c, std::int64_t x, std::int64_t y) {
  return scurve_rho2_q26(c.centre_x, c.centre_y, c.inv_radius2, x, y);
}

/// The S-curve step (fixed point, Q16 raw coordinates).
STARCAL_HOT_INLINE void scurve_correct(const FixedScurveTable& c, std::int64_t& x, std::int64_t& y) {
  const std::int64_t rho2 = scurve_rho2_fixed(c, x, y);
  const std::int64_t cx = detail::scurve_axis_fixed(c.x_base, c.x_slope, c.bins, x, rho2);
  const std::int64_t cy = detail::scurve_axis_fixed(c.y_base, c.y_slope, c.bins, y, rho2);
  x += cx;
  y += cy;
}

}  // namespace detail

}  // namespace starcal::flight
