// The pixel-phase (S-curve) correction: the one definition of what the
// ground fitter estimates, the table carries and the flight runtime applies.
//
// A windowed centre of gravity over a PSF sampled by a few pixels is biased
// toward the window's centre pixel; the bias repeats every pixel, so no mesh
// of calibration nodes degrees apart can follow it. It is removed from every
// measured centroid FIRST, before the polynomial and zone corrections (whose
// mesh nodes are themselves S-curve-corrected centroids).
//
// Per axis a in {x, y}, with the measured centroid (x, y) in pixels of the
// centroider's frame (pixel centres at integers):
//   p     = a - floor(a)                       measured sub-pixel phase, [0, 1)
//   t     = p * bins,  k = floor(t),  u = t - k,  k1 = (k + 1) mod bins
//   rho2  = ((x - centre_x)^2 + (y - centre_y)^2) * inv_radius2
//   T[m]  = base_a[m] + slope_a[m] * rho2       shape changes linearly with rho2
//   c_a   = (1 - u) * T[k] + u * T[k1]          periodic linear interpolation
//   a'    = a + c_a                             the correction is ADDED
// The x correction depends on the x phase only (and y on y): a Gaussian PSF
// integrated over square pixels in a square window is separable.
//
// Flight rules apply (C++17, no heap, bounded loops).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace starcal::common {

inline constexpr std::uint16_t kScurveMinBins = 4u;
inline constexpr std::uint16_t kScurveMaxBins = 64u;
/// No pixel-phase bias of a real centroider reaches a pixel: a table whose
/// correction could is refused (|base| + |slope| * max rho2 <= this).
inline constexpr double kScurveMaxCorrectionPx = 1.0;

struct ScurveModel {
  std::uint16_t bins = 0;        ///< kScurveMinBins..kScurveMaxBins
  double centre_x_px = 0.0;      ///< centre of the field dependence (fitted to the scan, or the principal point)
  double centre_y_px = 0.0;
  double inv_radius2 = 0.0;      ///< 1/px^2: rho2 = r^2 * inv_radius2 is about 1 in the corners
  std::array<double, kScurveMaxBins> x_base{};   ///< px, bins used
  std::array<double, kScurveMaxBins> x_slope{};  ///< px per unit rho2
  std::array<double, kScurveMaxBins> y_base{};
  std::array<double, kScurveMaxBins> y_slope{};
};

/// The reference evaluation (double): the ground's fit and the flight
/// runtime's tests both use it. Returns the correction c_a for one axis.
inline double scurve_axis_correction(const std::array<double, kScurveMaxBins>& base,
                                     const std::array<double, kScurveMaxBins>& slope,
                                     std::uint16_t bins, double a, double rho2) {
  const double p = a - std::floor(a);
  double t = p * static_cast<double>(bins);
  auto k = static_cast<std::uint16_t>(t);
  if (k >= bins) k = static_cast<std::uint16_t>(bins - 1u);  // p rounds to 1.0 just below an integer
  const double u = t - static_cast<double>(k);
  const std::uint16_t k1 = static_cast<std::uint16_t>((k + 1u) % bins);
  const double tk = base[k] + slope[k] * rho2;
  const double tk1 = base[k1] + slope[k1] * rho2;
  return (1.0 - u) * tk + u * tk1;
}

/// Both axes: writes the corrected centroid (x + c_x, y + c_y).
inline void scurve_apply(const ScurveModel& m, double x, double y, double& xc, double& yc) {
  const double dx = x - m.centre_x_px;
  const double dy = y - m.centre_y_px;
  const double rho2 = (dx * dx + dy * dy) * m.inv_radius2;
  xc = x + scurve_axis_correction(m.x_base, m.x_slope, m.bins, x, rho2);
  yc = y + scurve_axis_correction(m.y_base, m.y_slope, m.bins, y, rho2);
}

}  // namespace starcal::common
