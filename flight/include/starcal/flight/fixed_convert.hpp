// Host-side conversions between Fixed<Q> and floating point, for tests, the
// ground tools and telemetry displays. Not used by the flight correction
// path (which must stay free of float on FPU-less processors).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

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

/// A centroid given in double, as the runtime scalar S takes it: for float,
/// a finite value beyond float's range saturates to the largest finite float
/// (the plain conversion is undefined behaviour), so that it is off the
/// detector in every runtime, as in double; NaN and ±inf stay what they are.
/// FixedPx: rounded to Q16 and saturated (fixed_from_double). double: as is.
template <typename S>
inline S centroid_from_double(double v) {
  if constexpr (std::is_same<S, FixedPx>::value) {
    return fixed_from_double<16>(v);
  } else if constexpr (std::is_same<S, float>::value) {
    constexpr double kMax = static_cast<double>(std::numeric_limits<float>::max());
    if (v > kMax && v <= std::numeric_limits<double>::max()) return std::numeric_limits<float>::max();
    if (v < -kMax && v >= -std::numeric_limits<double>::max()) return -std::numeric_limits<float>::max();
    return static_cast<float>(v);
  } else {
    static_assert(std::is_same<S, double>::value, "runtime scalars: double, float, FixedPx");
    return v;
  }
}

}  // namespace starcal::flight
