// The temperature block (BlockTag::kThermal) of a version-2 table: the
// temperature model of thermal_model.hpp, stored in the table's stored kind.
// docs/table-format.md documents it byte by byte.
//
// Payload (offsets from the payload's start, little-endian):
//   [0]      u8  order             1 (linear) or 2 (quadratic)
//   [1]      u8  q_temperature     fixed: fractional bits of reference_c, lo_c, hi_c
//   [2]      u8  q_d1              fixed: ... of d1[21]
//   [3]      u8  q_d2              fixed: ... of d2[21]
//   [4, 8)   u32 reserved          0
//   [8, ...) 45 scalars of the table's width, in this order:
//            reference_c, lo_c, hi_c, d1[0..20], d2[0..20]
//            (parameter order of thermal_model.hpp: f, x0, y0, rx[9], ry[9])
// The payload length is exactly 8 + 45·width. For f64/f32 tables the three
// Q bytes are 0; for fixed each is 0..kMaxQ. With order 1 every d2 is 0.
//
// The block is optional (not "must understand"): a runtime that skips it
// corrects every star with the optics at reference_c, as a table fitted at
// that one temperature would.
//
// Range limits (the decoder refuses a block outside them, kOutOfRange):
// |temperatures| <= kThermalMaxAbsC; lo_c <= reference_c <= hi_c;
// hi_c - lo_c <= kThermalMaxSpanC; |d1| <= kThermalMaxD1 px/°C;
// |d2| <= kThermalMaxD2 px/°C²; and the optics at every usable temperature
// [lo_c - kThermalMarginC, hi_c + kThermalMarginC] within the premises of
// the body (flight/thermal_decoder.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/thermal_model.hpp"

namespace starcal::common {

namespace thb {
inline constexpr std::size_t kOrder = 0;      // u8
inline constexpr std::size_t kQTemp = 1;      // u8
inline constexpr std::size_t kQD1 = 2;        // u8
inline constexpr std::size_t kQD2 = 3;        // u8
inline constexpr std::size_t kReserved = 4;   // u32 0
inline constexpr std::size_t kScalars = 8;    // first scalar
/// Scalar indices (k from kScalars, width w: byte kScalars + w·k).
inline constexpr std::size_t kReference = 0;
inline constexpr std::size_t kLo = 1;
inline constexpr std::size_t kHi = 2;
inline constexpr std::size_t kD1 = 3;                       ///< d1[p] at 3 + p
inline constexpr std::size_t kD2 = kD1 + kThermalParams;    ///< d2[p] at 24 + p
inline constexpr std::size_t kCount = kD2 + kThermalParams; ///< 45
}  // namespace thb

/// Range limits of the block (see the header comment). The coefficient
/// limits are far above any lens (the paper's optics: f changes by about
/// 0.08 px/°C) and keep the fixed-point evaluation in 64 bits.
inline constexpr double kThermalMaxAbsC = 1000.0;
inline constexpr double kThermalMaxSpanC = 200.0;
inline constexpr double kThermalMaxD1 = 64.0;
inline constexpr double kThermalMaxD2 = 0.0625;

/// Which Q byte applies to thermal scalar k.
enum class ThermalQClass : std::uint8_t { kTemperature, kD1, kD2 };

constexpr ThermalQClass thermal_q_class(std::size_t k) {
  return k < thb::kD1 ? ThermalQClass::kTemperature : (k < thb::kD2 ? ThermalQClass::kD1 : ThermalQClass::kD2);
}

constexpr std::size_t thermal_q_offset(ThermalQClass c) {
  return c == ThermalQClass::kTemperature ? thb::kQTemp : (c == ThermalQClass::kD1 ? thb::kQD1 : thb::kQD2);
}

/// Exact payload length for a scalar width.
constexpr std::size_t thermal_payload_size(std::size_t width) { return thb::kScalars + width * thb::kCount; }

/// Scalar k of a model in block order.
inline double thermal_scalar(const ThermalModel& m, std::size_t k) {
  if (k == thb::kReference) return m.reference_c;
  if (k == thb::kLo) return m.lo_c;
  if (k == thb::kHi) return m.hi_c;
  if (k < thb::kD2) return m.d1[k - thb::kD1];
  return m.d2[k - thb::kD2];
}

}  // namespace starcal::common
