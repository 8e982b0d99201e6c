// The temperature model: the one definition of what the ground fitter
// estimates from thermal-vacuum plateaus, the table carries in its thermal
// block and the flight runtime evaluates once per frame.
//
// The lens barrel and mount change the focal length, move the principal
// point and change the distortion with temperature. The table's own optics
// (f, x0, y0 and the 18 coefficients of the global polynomial, the paper's
// eq. 4 and 7) are those at the reference temperature T_ref; each of those
// kThermalParams parameters p follows a low-order polynomial in T:
//   d     = T - T_ref                                  (°C)
//   p(T)  = p(T_ref) + d1[k]·d + d2[k]·d²              (d2 = 0 when order 1)
// The zone mesh, its cells and the S-curve are those of T_ref: they hold the
// fine structure a few plateaus cannot resolve in temperature.
//
// The calibrated range is [lo_c, hi_c] (the coldest and warmest plateau).
// Within kThermalMarginC of it the model extrapolates; beyond, the
// temperature used is clamped to [lo_c - margin, hi_c + margin] and every
// star carries kStarTemperatureOutsideCalibration (status.hpp). A
// non-finite temperature is refused: the previous one stays in force.
//
// Flight rules apply (C++17, no heap, bounded loops).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace starcal::common {

/// Parameter order of the temperature model (and of its table block).
namespace thp {
inline constexpr std::size_t kF = 0;    ///< focal length, px
inline constexpr std::size_t kX0 = 1;   ///< principal point x, px
inline constexpr std::size_t kY0 = 2;   ///< principal point y, px
inline constexpr std::size_t kRx = 3;   ///< rx[0..8] at 3..11, px
inline constexpr std::size_t kRy = 12;  ///< ry[0..8] at 12..20, px
}  // namespace thp
inline constexpr std::size_t kThermalParams = 21;

/// How far beyond the calibrated range the model extrapolates without a flag.
inline constexpr double kThermalMarginC = 5.0;

struct ThermalModel {
  double reference_c = 0.0;  ///< T_ref: the table's own optics hold here
  double lo_c = 0.0;         ///< calibrated range: coldest plateau
  double hi_c = 0.0;         ///< warmest plateau
  std::uint8_t order = 1;    ///< 1 (linear) or 2 (quadratic)
  std::array<double, kThermalParams> d1{};  ///< per °C
  std::array<double, kThermalParams> d2{};  ///< per °C², zero when order == 1
};

/// The temperature the model is evaluated at for a requested temperature t
/// (finite): t itself within the margin, else the nearest end of the
/// widened range; `outside` says whether it was clamped.
inline double thermal_used_temperature(const ThermalModel& m, double t, bool& outside) {
  const double lo = m.lo_c - kThermalMarginC;
  const double hi = m.hi_c + kThermalMarginC;
  outside = t < lo || t > hi;
  return t < lo ? lo : (t > hi ? hi : t);
}

/// The reference evaluation (double): parameter k at temperature t (already
/// the used temperature), from its value at T_ref.
inline double thermal_parameter(const ThermalModel& m, std::size_t k, double base, double t) {
  const double d = t - m.reference_c;
  return base + d * (m.d1[k] + d * m.d2[k]);
}

}  // namespace starcal::common
