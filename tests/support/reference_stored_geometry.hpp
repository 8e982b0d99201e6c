// The stored-geometry checks as they were before they became one pass over
// the nodes (flight/include/starcal/flight/stored_geometry.hpp,
// check_mesh_nodes): three passes, each reading the nodes it needs from the
// bytes, returning at the first failure. Kept as the oracle of the one-pass
// version (tests/flight/test_stored_geometry.cpp): same status on every table.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/flight/stored_geometry.hpp"

namespace starcal::flight::reference_geometry {

using detail::plausibility::StoredTable;
using detail::stored_geometry::read_guess;
using detail::stored_geometry::StoredGuess;
using detail::stored_geometry::strictly_left;

/// Every node in [-W/2, 1.5W] x [-H/2, 1.5H] (Q16).
inline bool nodes_in_range(const StoredTable& v) {
  const std::int64_t W = v.h->detector_width, H = v.h->detector_height;
  constexpr std::int32_t q = TableRepr<FixedPx>::kQPx;
  const std::int64_t lo_x = detail::premise::kNodeLo.in_q(W, q), hi_x = detail::premise::kNodeHi.in_q(W, q);
  const std::int64_t lo_y = detail::premise::kNodeLo.in_q(H, q), hi_y = detail::premise::kNodeHi.in_q(H, q);
  const std::int32_t nodes = static_cast<std::int32_t>(v.h->geometry.nodes);
  for (std::int32_t k = 0; k < nodes; ++k) {  // bounded by kMaxMeshDim²
    std::int64_t x = 0, y = 0;
    if (!v.node(k, x, y) || x < lo_x || x > hi_x || y < lo_y || y > hi_y) return false;
  }
  return true;
}

/// Every enabled cell strictly convex and counter-clockwise A -> B -> D -> C
/// (a disabled cell adds no term and is exempt, as in the ground's packer).
inline common::TableStatus check_mesh_convex(const StoredTable& v) {
  const std::int32_t nx = v.h->nx, ny = v.h->ny;
  for (std::int32_t j = 0; j + 1 < ny; ++j) {  // bounded by kMaxMeshDim²
    for (std::int32_t i = 0; i + 1 < nx; ++i) {
      if (!v.enabled(j * (nx - 1) + i)) continue;
      const std::int32_t a = j * nx + i;
      const std::int32_t ring[4] = {a, a + 1, a + nx + 1, a + nx};  // A, B, D, C
      std::int64_t p[4][2];
      for (int k = 0; k < 4; ++k) {
        if (!v.node(ring[k], p[k][0], p[k][1])) return common::TableStatus::kOutOfRange;
      }
      for (int k = 0; k < 4; ++k) {
        if (!strictly_left(p[k], p[(k + 1) % 4], p[(k + 2) % 4])) return common::TableStatus::kBadMesh;
      }
    }
  }
  return common::TableStatus::kOk;
}

/// Bounded lookup: the guess at each cell centre (the mean of its corners,
/// Q16) within kMaxLookupSteps - 1 cells of that cell.
inline common::TableStatus check_lookup_bounded(const StoredTable& v) {
  StoredGuess g;
  if (!read_guess(v, g)) return common::TableStatus::kOutOfRange;
  const std::int32_t nx = v.h->nx, ny = v.h->ny;
  for (std::int32_t j = 0; j + 1 < ny; ++j) {  // bounded by kMaxMeshDim²
    for (std::int32_t i = 0; i + 1 < nx; ++i) {
      const std::int32_t a = j * nx + i;
      const std::int32_t corners[4] = {a, a + 1, a + nx, a + nx + 1};
      std::int64_t sx = 0, sy = 0;
      for (int k = 0; k < 4; ++k) {
        std::int64_t x = 0, y = 0;
        if (!v.node(corners[k], x, y)) return common::TableStatus::kOutOfRange;
        sx += x;
        sy += y;
      }
      std::int32_t gi = 0, gj = 0;
      detail::guess_cell(g, static_cast<StoredGuess::Px>(sx / 4), static_cast<StoredGuess::Px>(sy / 4), gi, gj);
      const std::int32_t di = gi > i ? gi - i : i - gi;
      const std::int32_t dj = gj > j ? gj - j : j - gj;
      if (di > common::kMaxLookupSteps - 1 || dj > common::kMaxLookupSteps - 1) {
        return common::TableStatus::kLookupUnbounded;
      }
    }
  }
  return common::TableStatus::kOk;
}

/// The checks in their original order (check_stored_geometry before the merge).
inline common::TableStatus check_stored_geometry(const std::uint8_t* bytes, const common::TableHeader& h) {
  using common::TableStatus;
  namespace sc = common::sc;
  const StoredTable v{bytes, &h};
  if (detail::plausibility::check_focal_length(v) != TableStatus::kOk || !nodes_in_range(v) ||
      !detail::stored_geometry::in_box(v, sc::kCentreX, sc::kCentreY) ||
      !detail::stored_geometry::in_box(v, sc::kX0, sc::kY0)) {
    return TableStatus::kOutOfRange;
  }
  std::int64_t poly_x = 0, poly_y = 0;
  if (detail::plausibility::polynomial_bound(v, poly_x, poly_y) != TableStatus::kOk) return TableStatus::kOutOfRange;
  const TableStatus st = check_mesh_convex(v);
  if (st != TableStatus::kOk) return st;
  return check_lookup_bounded(v);
}

}  // namespace starcal::flight::reference_geometry
