// The S-curve block (BlockTag::kScurve) of a version-2 table: the
// pixel-phase correction of scurve_model.hpp, stored in the table's stored
// kind. docs/table-format.md documents it byte by byte.
//
// Payload (offsets from the payload's start, little-endian):
//   [0, 2)   u16 bins              kScurveMinBins..kScurveMaxBins
//   [2]      u8  q_centre          fixed: fractional bits of centre_x, centre_y
//   [3]      u8  q_inv_radius2     fixed: ... of inv_radius2
//   [4]      u8  q_base            fixed: ... of the base tables
//   [5]      u8  q_slope           fixed: ... of the slope tables
//   [6, 8)   u16 reserved          0
//   [8, ...) 3 + 4·bins scalars of the table's width, in this order:
//            centre_x, centre_y, inv_radius2, x_base[bins], x_slope[bins],
//            y_base[bins], y_slope[bins]
// The payload length is exactly 8 + width·(3 + 4·bins). For f64/f32 tables
// the four Q bytes are 0; for fixed each is 0..kMaxQ.
//
// Range limits (the decoder refuses a block outside them, kOutOfRange):
//   centre inside the clamp box [-W/4, 1.25W] x [-H/4, 1.25H];
//   inv_radius2 in [kScurveMinInvRadius2, ...] with the largest rho2 over the
//   detector's corners <= kScurveMaxRho2; |slope| <= kScurveMaxSlopePx;
//   |base[m]| + |slope[m]|·max rho2 <= kScurveMaxCorrectionPx for every m
//   and axis (the correction of any centroid on the detector stays within a
//   pixel; the fixed-point runtime's range analysis relies on it); the phase
//   slope bins·max(|Δbase[m]|, |Δbase[m] + Δslope[m]·max rho2|) <=
//   kScurveMaxPhaseSlope for every m and axis (Δ: entry (m+1) mod bins less
//   entry m).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/scurve_model.hpp"
#include "starcal/common/table_layout.hpp"

namespace starcal::common {

namespace scb {
inline constexpr std::size_t kBins = 0;         // u16
inline constexpr std::size_t kQCentre = 2;      // u8
inline constexpr std::size_t kQInvRadius2 = 3;  // u8
inline constexpr std::size_t kQBase = 4;        // u8
inline constexpr std::size_t kQSlope = 5;       // u8
inline constexpr std::size_t kReserved = 6;     // u16 0
inline constexpr std::size_t kScalars = 8;      // first scalar
/// Scalar indices (k from kScalars, width w: byte kScalars + w·k).
inline constexpr std::size_t kCentreX = 0;
inline constexpr std::size_t kCentreY = 1;
inline constexpr std::size_t kInvRadius2 = 2;
inline constexpr std::size_t kTables = 3;  ///< x_base at 3, x_slope at 3 + bins, y_base, y_slope after
}  // namespace scb

/// Largest rho2 = r²·inv_radius2 over the detector a block may imply, and
/// the smallest inv_radius2 (1/px², a radius of 10^6 px).
inline constexpr double kScurveMaxRho2 = 16.0;
inline constexpr double kScurveMinInvRadius2 = 1e-12;
inline constexpr double kScurveMaxSlopePx = 64.0;
/// Largest phase slope a block may have: how fast the correction changes
/// with the centroid along its axis, in px of correction per px of centroid
/// (dc/dp = bins·(T[m+1] - T[m]) inside bin m). The steepest S-curve the
/// fitter wrote from simulated scans of an undersampled PSF is about 5 px/px;
/// the limit leaves three times that. A rounding of the centroid before the
/// correction (float's, Q16's) is amplified by 1 + the phase slope, so the
/// limit also bounds what the input's rounding can cost (docs/table-format.md).
inline constexpr double kScurveMaxPhaseSlope = 16.0;

/// Which Q byte applies to S-curve scalar k.
enum class ScurveQClass : std::uint8_t { kCentre, kInvRadius2, kBase, kSlope };

constexpr ScurveQClass scurve_q_class(std::size_t k, std::size_t bins) {
  if (k < scb::kInvRadius2) return ScurveQClass::kCentre;
  if (k == scb::kInvRadius2) return ScurveQClass::kInvRadius2;
  const std::size_t table = (k - scb::kTables) / (bins == 0u ? 1u : bins);  // 0 x_base, 1 x_slope, 2 y_base, 3 y_slope
  return (table % 2u) == 0u ? ScurveQClass::kBase : ScurveQClass::kSlope;
}

constexpr std::size_t scurve_q_offset(ScurveQClass c) {
  return c == ScurveQClass::kCentre        ? scb::kQCentre
         : c == ScurveQClass::kInvRadius2 ? scb::kQInvRadius2
         : c == ScurveQClass::kBase       ? scb::kQBase
                                          : scb::kQSlope;
}

constexpr std::size_t scurve_scalar_count(std::size_t bins) { return scb::kTables + 4u * bins; }

/// Exact payload length for a width and a bin count.
constexpr std::size_t scurve_payload_size(std::size_t width, std::size_t bins) {
  return scb::kScalars + width * scurve_scalar_count(bins);
}

/// Scalar k of a model in block order.
inline double scurve_scalar(const ScurveModel& m, std::size_t k) {
  if (k == scb::kCentreX) return m.centre_x_px;
  if (k == scb::kCentreY) return m.centre_y_px;
  if (k == scb::kInvRadius2) return m.inv_radius2;
  const std::size_t bins = m.bins;
  const std::size_t table = (k - scb::kTables) / bins;
  const std::size_t i = (k - scb::kTables) % bins;
  const std::array<double, kScurveMaxBins>* t[4] = {&m.x_base, &m.x_slope, &m.y_base, &m.y_slope};
  return (*t[table])[i];
}

/// The largest rho2 of model m over the detector's corners (-0.5, W - 0.5) x
/// (-0.5, H - 0.5), in double: what the ground checks before it writes a
/// block (the runtimes decide the same in integers, scurve_decoder.hpp).
inline double scurve_max_rho2(const ScurveModel& m, double W, double H) {
  double r2 = 0.0;
  const double xs[2] = {-0.5, W - 0.5}, ys[2] = {-0.5, H - 0.5};
  for (double x : xs) {
    for (double y : ys) {
      const double dx = x - m.centre_x_px, dy = y - m.centre_y_px;
      r2 = std::fmax(r2, (dx * dx + dy * dy) * m.inv_radius2);
    }
  }
  return r2;
}

/// The phase slope of model m on a W x H detector (px/px): the largest over
/// bins and axes of bins·|Δbase + Δslope·rho2| at rho2 = 0 and at the largest
/// rho2 (linear in rho2, so its largest magnitude over the detector is at
/// one of the two). Compared with kScurveMaxPhaseSlope.
inline double scurve_phase_slope(const ScurveModel& m, double W, double H) {
  const double r2 = scurve_max_rho2(m, W, H);
  const std::size_t n = m.bins;
  double s = 0.0;
  const std::array<double, kScurveMaxBins>* base[2] = {&m.x_base, &m.y_base};
  const std::array<double, kScurveMaxBins>* slope[2] = {&m.x_slope, &m.y_slope};
  for (std::size_t axis = 0; axis < 2u; ++axis) {
    for (std::size_t k = 0; k < n && k < kScurveMaxBins; ++k) {
      const std::size_t k1 = (k + 1u) % n;
      const double db = (*base[axis])[k1] - (*base[axis])[k], ds = (*slope[axis])[k1] - (*slope[axis])[k];
      s = std::fmax(s, static_cast<double>(n) * std::fmax(std::fabs(db), std::fabs(db + ds * r2)));
    }
  }
  return s;
}

/// Half a step of a float centroid on a W x H detector (px): half an ulp of
/// the largest coordinate on it, max(W, H) - 0.5 (a 24-bit significand).
inline double float_centroid_half_step_px(double W, double H) {
  const double top = std::fmax(W, H) - 0.5;
  double step = std::ldexp(1.0, -24);  // the ulp of floats in [0.5, 1), doubled with each octave
  double limit = 1.0;
  for (int e = 0; e < 32 && limit <= top; ++e) {
    limit *= 2.0;
    step *= 2.0;
  }
  return 0.5 * step;
}

/// What rounding a centroid by at most half_step_px on each axis before the
/// correction can add to the angle of its star vector (arcsec), to first
/// order: each axis amplified by 1 + the table's phase slope, the two axes
/// together by at most √2, at most 1/f rad per px (f in px). The runtimes'
/// own arithmetic comes on top (docs/table-format.md: the float bound).
inline double centroid_rounding_arcsec(double half_step_px, double phase_slope, double f_px) {
  return 1.4142135623730951 * (1.0 + phase_slope) * half_step_px * 206264.80624709636 / f_px;
}

}  // namespace starcal::common
