// The mesh in the fixed-point runtime's integers, for the exact lookup of a
// floating runtime (TableInfo::exact_lookup; docs/design.md "Cell lookup").
//
// Why: a floating runtime rounds the nodes and evaluates each edge test in
// its own arithmetic. In a mesh whose cells are all well-conditioned
// (stored_geometry.hpp, well_conditioned_cell) that moves its answer only
// for stars within rounding of an edge or a rim threshold. In a mesh with a
// folded or nearly degenerate cell (only a disabled cell can be folded) the
// line of an edge can run through a cell, or an edge's side be its nodes'
// rounding, and then float, double and fixed point each found their own
// cell, or none, for stars tens of pixels from any edge. So such a table is
// located by one computation in every runtime: the fixed-point runtime's
// guess, walk and rim rule (cell_lookup.hpp) on these Q16 nodes, at the
// star's centroid truncated toward zero to Q16, and its lookup grid sends
// every star there (build_lookup_grid).
//
// The fields are what cell_lookup.hpp's functions read of a table, in the
// fixed-point runtime's types, and hold exactly the fixed-point runtime's
// values (the same conversions of the stored numbers), so the answer is its
// answer. The edge lines are made from the nodes per step (no stored
// lines: 16 bytes an edge less, and only stars of such a table pay).
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/flight/edge_line.hpp"

namespace starcal::flight {

/// What cell_lookup.hpp reads of a representation: the fixed-point
/// runtime's (coefficient_table.hpp checks that they agree).
struct ExactLookupRepr {
  using Px = std::int32_t;        // Q16
  using GuessLin = std::int32_t;  // Q30
  using GuessOff = std::int32_t;  // Q16
  static constexpr bool kFixed = true;
  static constexpr std::int64_t kOnePx = std::int64_t{1} << 16;
};

/// The mesh's nodes per axis (named as a table's info: what cell_lookup.hpp reads).
struct ExactLookupDims {
  std::int32_t nx = 0;
  std::int32_t ny = 0;
};

template <std::size_t MaxNx, std::size_t MaxNy>
struct ExactLookupMesh {
  using Repr = ExactLookupRepr;
  using Px = Repr::Px;
  using Edge = EdgeLine<std::int32_t, std::int64_t>;
  static constexpr std::size_t kMaxNx = MaxNx;
  static constexpr std::size_t kMaxNy = MaxNy;
  static constexpr std::size_t kMaxNodes = MaxNx * MaxNy;

  ExactLookupDims info;
  Repr::GuessLin ux = 0, uy = 0, vx = 0, vy = 0;  // Q30 cells per px
  Repr::GuessOff u0 = 0, v0 = 0;                  // Q16 cells
  Px node_x[kMaxNodes]{};                         // Q16
  Px node_y[kMaxNodes]{};
  Px col_mean_x[MaxNx]{};  // the rim rule's thresholds, Q16
  Px row_mean_y[MaxNy]{};

  /// Edge line A -> B from the nodes (the fixed-point decoder's make_edge).
  Edge line(std::int32_t ia, std::int32_t ib) const { return q16_edge_line(node_x[ia], node_y[ia], node_x[ib], node_y[ib]); }
  /// Vertical edge j*nx + i: node (i, j) -> (i, j + 1).
  Edge vedge(std::int32_t k) const { return line(k, k + info.nx); }
  /// Horizontal edge j*(nx-1) + i: node (i, j) -> (i + 1, j).
  Edge hedge(std::int32_t k) const {
    const std::int32_t a = k + k / (info.nx - 1);  // j*nx + i
    return line(a, a + 1);
  }
};

/// Every member, in declaration order (coefficient_table.hpp's protocol).
template <typename Visitor>
void for_each_member(const ExactLookupDims& d, Visitor&& v) {
  v(d.nx);
  v(d.ny);
}
template <std::size_t MaxNx, std::size_t MaxNy, typename Visitor>
void for_each_member(const ExactLookupMesh<MaxNx, MaxNy>& m, Visitor&& v) {
  const std::size_t nx = static_cast<std::size_t>(m.info.nx), ny = static_cast<std::size_t>(m.info.ny);
  const bool dims_ok = nx >= 2u && ny >= 2u && nx <= MaxNx && ny <= MaxNy;
  constexpr std::size_t kNodes = MaxNx * MaxNy;
  v(m.info);
  v(m.ux); v(m.uy); v(m.vx); v(m.vy); v(m.u0); v(m.v0);
  v(m.node_x, dims_ok ? nx * ny : 0u, kNodes); v(m.node_y, dims_ok ? nx * ny : 0u, kNodes);
  v(m.col_mean_x, dims_ok ? nx : 0u, MaxNx); v(m.row_mean_y, dims_ok ? ny : 0u, MaxNy);
}

/// What the fixed-point runtime's table holds of its own: no copy (one byte,
/// unused, so that the member has an object to list).
struct NoExactLookupMesh {
  std::uint8_t unused = 0;
};
template <typename Visitor>
void for_each_member(const NoExactLookupMesh& m, Visitor&& v) {
  v(m.unused);
}

namespace detail {

/// The star's centroid for the exact lookup: x·2^16 truncated toward zero,
/// exact in float and double alike (a power-of-two scaling, then a
/// truncation), so both hand the walk the same integer. |x| is within the
/// clamp box or the grid's margin of the detector (|x| < 2^14 px for a
/// detector of at most 8192 px, the exact lookup's premise), so it fits.
template <typename T>
inline std::int32_t exact_lookup_q16(T x) {
  return static_cast<std::int32_t>(x * static_cast<T>(65536));
}

}  // namespace detail

}  // namespace starcal::flight
