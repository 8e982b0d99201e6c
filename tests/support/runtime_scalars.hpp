// The three runtime scalars in typed tests: a centroid in scalar S from a
// double, and the packed-table kind that matches S.
#pragma once

#include <type_traits>

#include "starcal/common/table_layout.hpp"
#include "starcal/flight/fixed_convert.hpp"

namespace starcal::testing {

template <typename S>
S to_scalar(double v) {
  if constexpr (std::is_same<S, flight::FixedPx>::value) {
    return flight::fixed_from_double<16>(v);
  } else {
    return static_cast<S>(v);
  }
}

template <typename S>
common::ScalarKind stored_kind_of() {
  if constexpr (std::is_same<S, double>::value) return common::ScalarKind::kF64;
  if constexpr (std::is_same<S, float>::value) return common::ScalarKind::kF32;
  return common::ScalarKind::kFixed;
}

}  // namespace starcal::testing
