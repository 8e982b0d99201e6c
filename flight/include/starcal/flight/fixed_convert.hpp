// Host-side conversions between Fixed<Q> and floating point, for tests, the
// ground tools and telemetry displays. Not used by the flight correction
// path (which must stay free of float on FPU-less processors).
#pragma once

#include <cmath>
#include <cstdint>

#include "starcal/flight/fixed.hpp"

namespace starcal::flight {

template <int Q>
inline double to_double(Fixed<Q> v) {
  return std::ldexp(static_cast<double>(v.raw()), -Q);
}

/// Rounded to nearest and saturated; NaN maps to 0.
template <int Q>
inline Fixed<Q> fixed_from_double(double v) {
  if (!(v == v)) return Fixed<Q>{};
  const double scaled = std::round(std::ldexp(v, Q));
  if (scaled >= 2147483647.0) return Fixed<Q>::max();
  if (scaled <= -2147483648.0) return Fixed<Q>::lowest();
  return Fixed<Q>::from_raw(static_cast<std::int32_t>(scaled));
}

}  // namespace starcal::flight
