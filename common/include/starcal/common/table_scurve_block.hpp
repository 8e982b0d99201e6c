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
//   pixel; the fixed-point runtime's range analysis relies on it).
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

}  // namespace starcal::common
