// The corrected star direction in the sensor frame (the paper's eq. 10) and the
// per-star result of a correction.
#pragma once

#include "starcal/common/status.hpp"

namespace starcal::flight {

/// Unit vector L = normalize(-(x' - x0), -(y' - y0), f) (the paper's eq. 10).
template <typename V>
struct StarVector {
  V x{};
  V y{};
  V z{};
};

/// One corrected centroid: the corrected pixel position x' = x + Δ (eq. 7 + 8),
/// its unit vector, and the StarStatus flags (common/status.hpp).
template <typename Px, typename V>
struct CorrectedStar {
  Px x_px{};
  Px y_px{};
  StarVector<V> v{};
  common::StarStatus status = common::kStarOk;
};

}  // namespace starcal::flight
