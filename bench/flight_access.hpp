// The flight runtime as the benchmarks and the counting drivers use it: one
// TableStore per scalar type with the capacity a 10 x 10 mesh needs (16 x 16),
// and the inputs converted to each runtime scalar.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"

namespace starcal::bench {

inline constexpr std::size_t kCapNx = 16, kCapNy = 16;
inline constexpr int kBatch = 1024;  ///< stars per frame

template <typename S>
using Store = flight::TableStore<S, kCapNx, kCapNy>;
template <typename S>
using Table = flight::CoefficientTable<S, kCapNx, kCapNy>;
template <typename S>
using Result = flight::CorrectedStar<S, typename flight::TableRepr<S>::Vec>;

template <typename S>
inline S to_scalar(double v) {
  if constexpr (std::is_same_v<S, flight::FixedPx>) {
    return flight::fixed_from_double<16>(v);
  } else {
    return static_cast<S>(v);
  }
}

template <typename V>
inline double to_real(V v) {
  if constexpr (std::is_floating_point_v<V>) {
    return static_cast<double>(v);
  } else {
    return flight::to_double(v);
  }
}

/// Feeds the previous result into the next input without changing its value
/// (zero is a run-time 0 the compiler cannot see through): makes the latency
/// chain without adding more than one dependent operation per star.
template <typename S, typename R>
inline S chain(S next, const R& prev, S zero) {
  if constexpr (std::is_same_v<S, flight::FixedPx>) {
    return S::from_raw(next.raw() + (prev.v.z.raw() & zero.raw()));
  } else {
    return next + prev.v.z * zero;
  }
}

}  // namespace starcal::bench
