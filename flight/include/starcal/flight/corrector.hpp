// Correction of star centroids and their unit vectors: the global
// polynomial (the paper's eq. 7), the cell's bilinear term (eq. 8, local form), and
// the star vector (eq. 10). One star per call, or a bounded batch.
//
//   x  <- x + c_x(x, y)   the pixel-phase (S-curve) step, only when the table
//                         has an S-curve block (scurve_corrector.hpp)
//   x' = x + Δx_poly(xn, yn) + Δx_cell(s, t)       (likewise y')
//   xn = (x - cx)·inv_scale,  s = (x - node_x(i,j))·inv_cell
//   L  = normalize(-(x' - x0), -(y' - y0), f)
//
// The cell is the one containing the measured centroid after its S-curve
// step (the nodes are S-curve-corrected measured centroids). The S-curve
// step applies to centroids on the detector only; it moves them by at most
// kScurveMaxCorrectionPx, inside the lookup grid (which then extends beyond
// the detector) and inside the clamp box, so the analysis below holds for
// the corrected centroid. Work per star is constant: no loop depends on data
// beyond the bounded cell walk (cell_lookup.hpp).
//
// Per-star status flags (common/status.hpp): extrapolated (outside the mesh:
// border cell by clamped index), flagged cell (synthesised corner or disabled;
// a disabled cell's bilinear term is zero, so the polynomial alone applies),
// off the detector (corrected at the nearest point of the box [-W/4, 1.25W] x
// [-H/4, 1.25H], which contains the detector; x_px/y_px are then the
// corrected box point), non-finite input (output: the input echoed and the
// zero vector), numerical fault (float/double only: the arithmetic gave no
// finite unit vector; the fixed-point path always gives one by the range
// analysis below, and the decoder's plausibility checks keep the floating
// paths from it on the detector, so all three decide alike).
//
// ---------------------------------------------------------------------------
// Fixed-point range analysis (runtime scalar FixedPx = Q16 pixels; the
// decoder enforces every premise, returning kOutOfRange otherwise; the
// premises are named in load_premises.hpp, the Q formats and the shift
// offsets below in TableRepr<FixedPx>):
//   premises: W, H <= 8192 px; nodes in [-W/2, 1.5W]; centre, x0, y0 in the
//   box [-W/4, 1.25W] x [-H/4, 1.25H]; f >= 1.5·max(W, H); |rx|,|ry| <= 256 px;
//   |g| <= 512 px; |guess slopes| <= 1 cell/px; |guess offsets| <= 16384.
//   The optics f, x0, y0, rx, ry are the table's own or a frame's
//   (frame_optics.hpp); the decoder checks the premises on them at every
//   temperature a frame can ask for (thermal_decoder.hpp), and a frame's
//   values are clamped into the checked bounds.
//   input  x, y: clamped into the box (stars outside are flagged off-detector),
//          so |x| < 1.25·8192 < 2^14 px, raw Q16 < 2^30.
//   xn, yn (Q29): dx·m, dx < 2^30 raw, m < 2^31 -> product < 2^61; then
//          clamped to ±1.5 (the detector itself maps inside ±1.5, checked).
//   monomials (Q29): |m_k| <= 1.5^3 = 3.375 < 4.
//   Δ_poly: Σ r_k·m_k in Q49 (Q20·Q29): Σ|r_k||m_k| <= 256·23.25 px -> < 2^62.
//   s, t (Q20): (x - node) < 2^15 px -> raw·m < 2^62; clamped to ±32 cells.
//   s·t (Q20) <= 1024 -> raw < 2^31; g·(s, t, st) in Q40 < 2^59 each.
//   Δ total (Q20): clamped to ±2048 px.
//   ex = x0 - x' (Q18): |ex| < 1.5·8192 + 2048 < 2^14 px -> raw < 2^32;
//          a = ex·(1/f) with 1/f = m·2^-sh, m < 2^30 -> product < 2^62.
//   a, b = ex/f, ey/f (Q30): |a| <= 1.5W/f <= 1 on the box; clamped to ±1.
//   n = 1 + a² + b² in [1, 3] (Q30, raw < 2^32 in int64); r = n^-1/2 by
//          multiply-only Newton (fixed.hpp); L = (a·r, b·r, r) in Q30.
// Resolution: Q16 input (7.6e-6 px), Q18 ex (3.8e-6 px): for f ≈ 3000 px
// about 0.0005″ each; Q29/Q30 terms below 1e-9. Measured max against double:
// see tests/flight/test_precision.cpp.
// ---------------------------------------------------------------------------
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "starcal/common/status.hpp"
#include "starcal/flight/cell_lookup.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/config.hpp"
#include "starcal/flight/scurve_corrector.hpp"
#include "starcal/flight/star_vector.hpp"
#include "starcal/flight/frame_optics.hpp"

namespace starcal::flight {

/// Largest batch one correct_batch() call processes; count is data, so it is
/// clamped to this and the number actually processed is returned.
inline constexpr std::size_t kMaxBatchStars = 4096u;

namespace detail {

/// Eq. 7, 8 and 10 for a centroid (x, y) in cell ci with status st so far
/// (floating point). The one body of the correction: correct_star() and the
/// frame batch (frame_corrector.hpp) both call it, so that they agree bit for
/// bit and a batch loop over it vectorises (no branch, no call).
/// The optics o (f, f_sq, x0, y0, rx, ry) are the table's own, or a frame's
/// (frame_optics.hpp): the same members, read through the same code.
template <bool kPairLoads = false, typename T, std::size_t NX, std::size_t NY, typename Optics>
STARCAL_HOT_INLINE CorrectedStar<T, T> correct_in_cell(const CoefficientTable<T, NX, NY>& t, const Optics& o, T x,
                                                      T y, std::uint32_t ci, common::StarStatus st) {
  // Eq. 7, re-associated around the shared squares so that both dependency
  // chains are short:  Δ = xn·(r0 + r2·xn + r3·yn + r5·xn² + r7·yn²)
  //                      + yn·(r1 + r4·yn + r6·xn² + r8·yn²)
  const T xn = x * t.inv_scale - t.centre_xs;
  const T yn = y * t.inv_scale - t.centre_ys;
  const T x2 = xn * xn;
  const T y2 = yn * yn;
  const T* a = o.rx;
  const T* b = o.ry;
  const T pax = (a[0] + a[2] * xn + a[3] * yn) + (a[5] * x2 + a[7] * y2);
  const T pbx = (a[1] + a[4] * yn) + (a[6] * x2 + a[8] * y2);
  const T pay = (b[0] + b[2] * xn + b[3] * yn) + (b[5] * x2 + b[7] * y2);
  const T pby = (b[1] + b[4] * yn) + (b[6] * x2 + b[8] * y2);
  const T dpx = xn * pax + yn * pbx;
  const T dpy = xn * pay + yn * pby;

  // Eq. 8 in the cell's local form (the layout keeps gxm, gym adjacent and
  // as, at adjacent; static_asserts in coefficient_table.hpp). Indexed from the flat array with a
  // 32-bit index: the form a vectorising compiler turns into gathers; with
  // kPairLoads (the float batch) each x/y coefficient pair is one 64-bit load.
  const auto& w = t.cell_words;
  const std::int32_t c = static_cast<std::int32_t>(ci) * CellWord::kCount;
  T gx0, gy0, gx1, gy1, gx2, gy2, gx3, gy3, as, at;
  load_pair<kPairLoads>(w, c + CellWord::gx(0), gx0, gy0);
  load_pair<kPairLoads>(w, c + CellWord::gx(1), gx1, gy1);
  load_pair<kPairLoads>(w, c + CellWord::gx(2), gx2, gy2);
  load_pair<kPairLoads>(w, c + CellWord::gx(3), gx3, gy3);
  load_pair<kPairLoads>(w, c + CellWord::kAs, as, at);
  const T s = x * t.inv_cell - as;
  const T u = y * t.inv_cell - at;
  const T dcx = (gx0 + gx1 * s) + u * (gx2 + gx3 * s);
  const T dcy = (gy0 + gy1 * s) + u * (gy2 + gy3 * s);

  const T xc = x + (dpx + dcx);
  const T yc = y + (dpy + dcy);

  // Eq. 10.
  const T ex = o.x0 - xc;
  const T ey = o.y0 - yc;
  const T n2 = ex * ex + ey * ey + o.f_sq;
  const T inv_norm = T(1) / std::sqrt(n2);
  CorrectedStar<T, T> r;
  r.x_px = xc;
  r.y_px = yc;
  r.v.x = ex * inv_norm;
  r.v.y = ey * inv_norm;
  r.v.z = o.f * inv_norm;
  // The last check: n2 >= f² > 0, so the vector is a finite unit vector
  // exactly when n2 is finite (an overflow gives the zero vector, a NaN
  // anywhere a NaN vector). A select, not a branch: the batch vectorises.
  const bool finite = n2 <= std::numeric_limits<T>::max();
  r.status = static_cast<common::StarStatus>(st | (finite ? 0u : common::kStarNumericalFault));
  return r;
}

}  // namespace detail

namespace detail {

/// The floating-point path (double or float) with optics o. Inlined into
/// each public overload (as a call, the optics as one more argument cost
/// the table-only path 3 instructions per star). The fixed-point path is
/// left to the compiler: forced inline, it cost 22 more.
template <typename T, std::size_t NX, std::size_t NY, typename Optics>
/// cell_out, when given, receives the star's cell (not written for a
/// non-finite centroid): what weighted_corrector.hpp reads the σ of.
STARCAL_HOT_INLINE CorrectedStar<T, T> correct_star_with(const CoefficientTable<T, NX, NY>& t, const Optics& o, T x,
                                                        T y, std::uint32_t* cell_out = nullptr) {
  using Table = CoefficientTable<T, NX, NY>;
  common::StarStatus st = common::kStarOk;
  std::uint32_t e = Table::kGridSlow;
  // One range test covers NaN too (every comparison with NaN is false).
  if (x >= t.det_lo_x && x < t.det_hi_x && y >= t.det_lo_y && y < t.det_hi_y) {
    // The S-curve first, on the measured centroid; the lookup grid extends
    // beyond the detector by more than the correction can move it.
    if (t.scurve.bins != 0) scurve_correct(t.scurve, x, y);
    e = grid_entry(t, x, y);
  } else {
    if (!(std::isfinite(x) && std::isfinite(y))) {
      CorrectedStar<T, T> bad;
      bad.x_px = x;
      bad.y_px = y;
      bad.status = common::kStarNonFinite;
      return bad;
    }
    // Off the detector: flagged, and corrected at the nearest point of the
    // box [-W/4, 1.25W] x [-H/4, 1.25H] (as in fixed point), so that even an
    // absurd finite centroid gets a finite unit vector.
    st |= common::kStarOffDetector;
    x = x < t.box_lo_x ? t.box_lo_x : (x > t.box_hi_x ? t.box_hi_x : x);
    y = y < t.box_lo_y ? t.box_lo_y : (y > t.box_hi_y ? t.box_hi_y : y);
  }
  const std::uint32_t ci = cell_of(t, e, x, y, st);
  if (cell_out != nullptr) *cell_out = ci;
  return correct_in_cell(t, o, x, y, ci, st);
}

/// The fixed-point input step: the S-curve and the grid entry for a star on
/// the detector, else the off-detector flag and the clamp into the box.
template <std::size_t NX, std::size_t NY>
inline std::uint32_t fixed_entry(const CoefficientTable<FixedPx, NX, NY>& t, std::int64_t& x, std::int64_t& y,
                                 common::StarStatus& st) {
  if (x >= t.det_lo_x && x < t.det_hi_x && y >= t.det_lo_y && y < t.det_hi_y) {
    if (t.scurve.bins != 0) scurve_correct(t.scurve, x, y);  // first, on the measured centroid
    return grid_entry(t, static_cast<std::int32_t>(x), static_cast<std::int32_t>(y));
  }
  st |= common::kStarOffDetector;
  x = fx::clamp_i64(x, t.box_lo_x, t.box_hi_x);
  y = fx::clamp_i64(y, t.box_lo_y, t.box_hi_y);
  return CoefficientTable<FixedPx, NX, NY>::kGridSlow;
}

/// Eq. 7 in Q29 normalised coordinates, Q49 accumulation, one rounding:
/// the polynomial's correction in Q20 (range analysis above).
template <std::size_t NX, std::size_t NY, typename Optics>
inline void fixed_polynomial(const CoefficientTable<FixedPx, NX, NY>& t, const Optics& o, std::int32_t xi,
                             std::int32_t yi, std::int64_t& dpx, std::int64_t& dpy) {
  using R = TableRepr<FixedPx>;
  using fx::mul_i32;
  using fx::mul_round;
  using fx::round_shift;
  constexpr std::int32_t kQ = R::kQNorm;
  constexpr std::int64_t kNormClamp = R::kMaxNormQ29;  // 1.5 in Q29
  const std::int32_t sh_n = t.inv_scale.shift - R::kShiftNorm;  // Q16·(m 2^-shift) -> Q29
  // |x - centre| <= 1.5 W (both in the box) < 2^30 raw
  const std::int32_t xn = fx::word(static_cast<std::int32_t>(fx::clamp_i64(
      round_shift(mul_i32(xi - t.centre_x, t.inv_scale.m), sh_n), -kNormClamp, kNormClamp)));
  const std::int32_t yn = fx::word(static_cast<std::int32_t>(fx::clamp_i64(
      round_shift(mul_i32(yi - t.centre_y, t.inv_scale.m), sh_n), -kNormClamp, kNormClamp)));
  // Monomials (Q29) of |xn|, |yn| <= 1.5: below 3.375·2^29 < 2^31.
  const std::int32_t x2 = fx::word(static_cast<std::int32_t>(mul_round<kQ>(xn, xn)));
  const std::int32_t xy = fx::word(static_cast<std::int32_t>(mul_round<kQ>(xn, yn)));
  const std::int32_t y2 = fx::word(static_cast<std::int32_t>(mul_round<kQ>(yn, yn)));
  const std::int32_t m[9] = {xn, yn, x2, xy, y2,
                             fx::word(static_cast<std::int32_t>(mul_round<kQ>(x2, xn))),
                             fx::word(static_cast<std::int32_t>(mul_round<kQ>(x2, yn))),
                             fx::word(static_cast<std::int32_t>(mul_round<kQ>(xn, y2))),
                             fx::word(static_cast<std::int32_t>(mul_round<kQ>(y2, yn)))};
  std::int64_t accx = 0;  // one multiply-accumulate (SMLAL) per term
  std::int64_t accy = 0;
  for (int k = 0; k < 9; ++k) {
    accx += mul_i32(o.rx[k], m[k]);
    accy += mul_i32(o.ry[k], m[k]);
  }
  dpx = fx::round_shift_c<kQ>(accx);  // Q20 (Q20 coefficients times Q29 monomials)
  dpy = fx::round_shift_c<kQ>(accy);
}

/// Eq. 8, local form, Q20: the cell term of cell ci.
template <std::size_t NX, std::size_t NY>
inline void fixed_cell_term(const CoefficientTable<FixedPx, NX, NY>& t, std::uint32_t ci, std::int32_t xi,
                            std::int32_t yi, std::int64_t& dcx, std::int64_t& dcy) {
  using R = TableRepr<FixedPx>;
  using fx::mul_i32;
  using fx::mul_round;
  using fx::round_shift;
  using fx::round_shift_c;
  const std::int32_t* g = t.cell(ci);
  constexpr std::int64_t kLocalClamp = R::kMaxLocal * R::kOneCoef;
  constexpr std::int32_t kQ = R::kQLocal;
  const std::int32_t sh_c = t.inv_cell.shift - R::kShiftLocal;  // Q16·(m 2^-shift) -> Q20
  // |x - node| <= 1.75 W < 2^30 raw (nodes in [-W/2, 1.5 W]); s, u within +-2^25.
  const std::int32_t s = fx::word(static_cast<std::int32_t>(fx::clamp_i64(
      round_shift(mul_i32(xi - g[CellWord::kAx], t.inv_cell.m), sh_c), -kLocalClamp, kLocalClamp)));
  const std::int32_t u = fx::word(static_cast<std::int32_t>(fx::clamp_i64(
      round_shift(mul_i32(yi - g[CellWord::kAy], t.inv_cell.m), sh_c), -kLocalClamp, kLocalClamp)));
  const std::int32_t su = fx::word(static_cast<std::int32_t>(mul_round<kQ>(s, u)));  // <= 2^30
  dcx = g[CellWord::gx(0)] + round_shift_c<kQ>(mul_i32(g[CellWord::gx(1)], s) + mul_i32(g[CellWord::gx(2)], u) +
                                               mul_i32(g[CellWord::gx(3)], su));
  dcy = g[CellWord::gy(0)] + round_shift_c<kQ>(mul_i32(g[CellWord::gy(1)], s) + mul_i32(g[CellWord::gy(2)], u) +
                                               mul_i32(g[CellWord::gy(3)], su));
}

/// Eq. 10 via a = -(x'-x0)/f, b = -(y'-y0)/f: L = (a, b, 1)/sqrt(1 + a² + b²),
/// from the box point (x, y) and its total correction (dx, dy) in Q20.
template <typename Optics>
inline void fixed_vector(const Optics& o, std::int64_t x, std::int64_t y, std::int64_t dx, std::int64_t dy,
                         CorrectedStar<FixedPx, FixedUnit>& r) {
  using R = TableRepr<FixedPx>;
  using fx::mul_i32;
  using fx::mul_round;
  using fx::round_shift;
  using fx::round_shift_c;
  constexpr std::int64_t kPxToEx = fx::pow2(R::kQEx - R::kQPx);  // Q16 -> Q18
  constexpr std::int32_t kQV = FixedUnit::kFracBits;             // Q30
  // ex (Q18) needs 33 bits; a, b are clamped to +-1 (Q30), 32-bit from there on.
  const std::int64_t ex = (static_cast<std::int64_t>(o.x0) - x) * kPxToEx - round_shift_c<R::kQCoef - R::kQEx>(dx);
  const std::int64_t ey = (static_cast<std::int64_t>(o.y0) - y) * kPxToEx - round_shift_c<R::kQCoef - R::kQEx>(dy);
  const std::int32_t sh_f = o.inv_f.shift - R::kShiftVec;  // Q18·(m 2^-shift) -> Q30
  constexpr std::int64_t kOne = R::kOneVec;  // 1.0 in Q30
  const std::int32_t av = fx::word(static_cast<std::int32_t>(fx::clamp_i64(round_shift(ex * o.inv_f.m, sh_f), -kOne, kOne)));
  const std::int32_t bv = fx::word(static_cast<std::int32_t>(fx::clamp_i64(round_shift(ey * o.inv_f.m, sh_f), -kOne, kOne)));
  const std::int64_t n = kOne + round_shift_c<kQV>(mul_i32(av, av) + mul_i32(bv, bv));
  const std::int32_t rn = fx::word(fx::rsqrt_q30(n));
  // |a|, |b| <= 2^30 and rn <= 2^30 (rsqrt_q30 of n >= 1): |a·rn| >> 30 <= 2^30.
  r.v.x = FixedUnit::from_raw(static_cast<std::int32_t>(mul_round<kQV>(av, rn)));
  r.v.y = FixedUnit::from_raw(static_cast<std::int32_t>(mul_round<kQV>(bv, rn)));
  r.v.z = FixedUnit::from_raw(rn);
}

/// The fixed-point path (see the range analysis above) with optics o. No
/// float anywhere. Every product takes two 32-bit operands (fx::mul_i32: one
/// SMULL on a 32-bit core; the range analysis bounds each operand), and
/// every rounding but the table-scaled ones shifts by a constant.
template <std::size_t NX, std::size_t NY, typename Optics>
inline CorrectedStar<FixedPx, FixedUnit> correct_star_with(const CoefficientTable<FixedPx, NX, NY>& t,
                                                           const Optics& o, FixedPx xin, FixedPx yin,
                                                           std::uint32_t* cell_out = nullptr) {
  using R = TableRepr<FixedPx>;
  CorrectedStar<FixedPx, FixedUnit> r;
  common::StarStatus st = common::kStarOk;
  std::int64_t x = xin.raw();
  std::int64_t y = yin.raw();
  const std::uint32_t e = fixed_entry(t, x, y, st);
  const std::int32_t xi = static_cast<std::int32_t>(x);  // the box is within +-2^30 raw
  const std::int32_t yi = static_cast<std::int32_t>(y);
  std::int64_t dpx = 0, dpy = 0, dcx = 0, dcy = 0;
  fixed_polynomial(t, o, xi, yi, dpx, dpy);
  const std::uint32_t ci = cell_of(t, e, xi, yi, st);
  if (cell_out != nullptr) *cell_out = ci;
  fixed_cell_term(t, ci, xi, yi, dcx, dcy);
  constexpr std::int64_t kCorrClamp = R::kMaxCorrection * R::kOneCoef;
  const std::int64_t dx = fx::clamp_i64(dpx + dcx, -kCorrClamp, kCorrClamp);  // Q20
  const std::int64_t dy = fx::clamp_i64(dpy + dcy, -kCorrClamp, kCorrClamp);
  // No saturation needed (range analysis): |x| < 1.25·8192 px = 2^29.4 raw,
  // |Δ| <= 2048 px = 2^27 raw, so the sum is below 2^30.
  r.x_px = FixedPx::from_raw(static_cast<std::int32_t>(x + fx::round_shift_c<R::kQCoef - R::kQPx>(dx)));
  r.y_px = FixedPx::from_raw(static_cast<std::int32_t>(y + fx::round_shift_c<R::kQCoef - R::kQPx>(dy)));
  fixed_vector(o, x, y, dx, dy, r);
  r.status = st;
  return r;
}

/// A star for a frame that does not belong to the table: the input echoed,
/// the zero vector, kStarNoTable.
template <typename Px, typename Vec>
inline CorrectedStar<Px, Vec> optics_mismatch_star(Px x, Px y) {
  CorrectedStar<Px, Vec> bad;
  bad.x_px = x;
  bad.y_px = y;
  bad.status = common::kStarNoTable;
  return bad;
}

/// The bit a star corrected with the table's own optics gets: a table with
/// a temperature model is meant to be corrected with a frame's optics
/// (frame_optics.hpp); without them the answer is the one at the reference
/// temperature, flagged so that it is never mistaken for a clean one.
template <typename Scalar, std::size_t NX, std::size_t NY>
inline common::StarStatus without_optics_status(const CoefficientTable<Scalar, NX, NY>& t) {
  return t.thermal.order != 0 ? common::kStarReferenceTemperature : common::kStarOk;
}

}  // namespace detail

/// The floating-point path (double or float), the table's own optics
/// (kStarReferenceTemperature when the table has a temperature model).
template <typename T, std::size_t NX, std::size_t NY,
          typename = std::enable_if_t<std::is_floating_point<T>::value>>
inline CorrectedStar<T, T> correct_star(const CoefficientTable<T, NX, NY>& t, T x, T y) {
  CorrectedStar<T, T> r = detail::correct_star_with(t, t, x, y);
  r.status = static_cast<common::StarStatus>(r.status | detail::without_optics_status(t));
  return r;
}

/// The fixed-point path, the table's own optics.
template <std::size_t NX, std::size_t NY>
inline CorrectedStar<FixedPx, FixedUnit> correct_star(const CoefficientTable<FixedPx, NX, NY>& t, FixedPx x,
                                                      FixedPx y) {
  CorrectedStar<FixedPx, FixedUnit> r = detail::correct_star_with(t, t, x, y);
  r.status = static_cast<common::StarStatus>(r.status | detail::without_optics_status(t));
  return r;
}

/// Any runtime, with the optics of a frame (frame_optics.hpp): the frame's
/// status (kStarTemperatureOutsideCalibration) is OR'ed into the star's.
template <typename Scalar, std::size_t NX, std::size_t NY>
inline CorrectedStar<Scalar, typename TableRepr<Scalar>::Vec> correct_star(const CoefficientTable<Scalar, NX, NY>& t,
                                                                          const FrameOptics<Scalar>& o, Scalar x,
                                                                          Scalar y) {
  using Vec = typename TableRepr<Scalar>::Vec;
  if (!detail::optics_match(t, o)) return detail::optics_mismatch_star<Scalar, Vec>(x, y);
  CorrectedStar<Scalar, Vec> r = detail::correct_star_with(t, o, x, y);
  r.status = static_cast<common::StarStatus>(r.status | o.status);
  return r;
}

/// Corrects min(count, kMaxBatchStars) stars from x[k], y[k] into out[k];
/// returns how many were processed (the caller loops for more).
template <typename Scalar, std::size_t NX, std::size_t NY>
inline std::size_t correct_batch(const CoefficientTable<Scalar, NX, NY>& t, const Scalar* x, const Scalar* y,
                                 std::size_t count,
                                 CorrectedStar<Scalar, typename TableRepr<Scalar>::Vec>* out) {
  if (x == nullptr || y == nullptr || out == nullptr) return 0u;
  const std::size_t n = count < kMaxBatchStars ? count : kMaxBatchStars;
  for (std::size_t k = 0; k < n; ++k) out[k] = correct_star(t, x[k], y[k]);
  return n;
}

/// The same with the optics of a frame (frame_optics.hpp).
template <typename Scalar, std::size_t NX, std::size_t NY>
inline std::size_t correct_batch(const CoefficientTable<Scalar, NX, NY>& t, const FrameOptics<Scalar>& o,
                                 const Scalar* x, const Scalar* y, std::size_t count,
                                 CorrectedStar<Scalar, typename TableRepr<Scalar>::Vec>* out) {
  if (x == nullptr || y == nullptr || out == nullptr) return 0u;
  const std::size_t n = count < kMaxBatchStars ? count : kMaxBatchStars;
  for (std::size_t k = 0; k < n; ++k) out[k] = correct_star(t, o, x[k], y[k]);
  return n;
}

}  // namespace starcal::flight
