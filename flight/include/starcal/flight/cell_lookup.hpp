// Bounded-time cell lookup on the zone mesh (the paper's §1.2; docs/design.md "Cell
// lookup"): an affine guess of the lattice index, then at most
// common::kMaxLookupSteps one-cell moves decided by the signs of the four edge tests,
// and a final check. Constant work per star, no search over the mesh.
//
// Edge test side(a, b, p) = (b - a) x (p - a): for an edge a -> b, positive
// when p is to its left. With nodes ordered i up x and j up y, a cell
// (i,j) has corners A=(i,j), B=(i+1,j), C=(i,j+1), D=(i+1,j+1) and contains
// p when side(A,C) <= 0, side(B,D) >= 0, side(A,B) >= 0, side(C,D) <= 0.
// A shared edge is always evaluated with the same node order, so two
// neighbouring cells agree on which side of it a point lies (in fixed point
// exactly; in float/double up to the compiler's evaluation of one formula).
//
// Rim rule (never "the nearest cell"; the same rule as the ground's zone_correction, so that
// the runtime reproduces the fitter everywhere): a point in no cell (the walk
// is blocked at the border, or, unreachable for validated tables, still
// moving after kMaxLookupSteps steps) is flagged extrapolated and gets the
// cell of the CLAMPED LATTICE INDEX, never the nearest cell:
//   i = #{ c in 1..nx-2 : mean x of node column c <= x },
//   j = #{ r in 1..ny-2 : mean y of node row r    <= y }.
// A point left of column 1 uses cell column 0, right of column nx-2 uses
// nx-2; the thresholds are single comparisons, so float/fixed/double can
// only disagree for points within rounding of a column/row mean.
//
// A table whose mesh has a cell that is not well-conditioned
// (TableInfo::exact_lookup) is located by every runtime with the
// fixed-point runtime's lookup on the Q16 nodes (locate_cell_exactly,
// exact_lookup_mesh.hpp): there a floating runtime's rounding of an edge
// line could move its answer far from any edge.
//
// This header is the per-star query; the lookup grid it reads is built at
// load time by lookup_grid_builder.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/config.hpp"

namespace starcal::flight::detail {

/// a = w[i], b = w[i + 1]. With kPair, for float on a little-endian host, as
/// one 64-bit load (memcpy, no aliasing question): a vectorising compiler then
/// fetches both with one 64-bit gather instead of two 32-bit ones, which on
/// x86 costs about half. Same values either way. (Array and index rather than
/// a pointer: indexed loads are what compilers turn into gathers.)
template <bool kPair, typename T, std::size_t N>
STARCAL_HOT_INLINE void load_pair(const T (&w)[N], std::int32_t i, T& a, T& b) {
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  if constexpr (kPair && std::is_same<T, float>::value) {
    std::uint64_t both = 0;
    std::memcpy(&both, &w[i], sizeof both);
    const std::uint32_t lo = static_cast<std::uint32_t>(both);
    const std::uint32_t hi = static_cast<std::uint32_t>(both >> 32);
    std::memcpy(&a, &lo, sizeof a);
    std::memcpy(&b, &hi, sizeof b);
    return;
  }
#endif
  a = w[i];
  b = w[i + 1];
}

struct CellHit {
  std::int32_t i = 0;
  std::int32_t j = 0;
  bool extrapolated = false;
  std::int32_t cell_index = 0;  ///< j*(nx-1) + i
};

template <typename Table>
using LookupAcc = std::conditional_t<Table::Repr::kFixed, std::int64_t, typename Table::Px>;

/// Side of p relative to the directed edge a -> b (see above). Fixed point:
/// Q16 differences below 2^30 in magnitude (decoder bounds nodes to
/// [-W/2, 1.5 W] and the corrector clamps p to [-W/4, 1.25 W], W <= 8192),
/// so each product is below 2^60 and the difference below 2^61.
template <typename Acc, typename Px>
inline Acc edge_side(Px ax, Px ay, Px bx, Px by, Px px, Px py) {
  return (static_cast<Acc>(bx) - static_cast<Acc>(ax)) * (static_cast<Acc>(py) - static_cast<Acc>(ay)) -
         (static_cast<Acc>(by) - static_cast<Acc>(ay)) * (static_cast<Acc>(px) - static_cast<Acc>(ax));
}

/// side(p) of a precomputed edge line: a·x + b·y + c (exact in fixed point:
/// |a|,|b| < 2^30, |x|,|y| < 2^30, |c| < 2^61, sum < 2^62).
template <typename Acc, typename Edge, typename Px>
STARCAL_HOT_INLINE Acc edge_line_side(const Edge& e, Px x, Px y) {
  return static_cast<Acc>(e.a) * static_cast<Acc>(x) + static_cast<Acc>(e.b) * static_cast<Acc>(y) +
         static_cast<Acc>(e.c);
}

/// The affine guess of the cell index, clamped into the valid cell range.
template <typename Table>
STARCAL_HOT_INLINE void guess_cell(const Table& t, typename Table::Px x, typename Table::Px y, std::int32_t& i, std::int32_t& j) {
  const std::int32_t imax = t.info.nx - 2;
  const std::int32_t jmax = t.info.ny - 2;
  if constexpr (Table::Repr::kFixed) {
    // u in Q16 cells: Q30 slope * Q16 px -> Q46, rounded to Q16.
    std::int64_t u = fx::round_shift(static_cast<std::int64_t>(t.ux) * x + static_cast<std::int64_t>(t.uy) * y, 30) + t.u0;
    std::int64_t v = fx::round_shift(static_cast<std::int64_t>(t.vx) * x + static_cast<std::int64_t>(t.vy) * y, 30) + t.v0;
    u = fx::clamp_i64(u, 0, static_cast<std::int64_t>(imax) * Table::Repr::kOnePx);
    v = fx::clamp_i64(v, 0, static_cast<std::int64_t>(jmax) * Table::Repr::kOnePx);
    i = static_cast<std::int32_t>(u >> 16);
    j = static_cast<std::int32_t>(v >> 16);
  } else {
    using T = typename Table::Px;
    T u = t.ux * x + t.uy * y + t.u0;
    T v = t.vx * x + t.vy * y + t.v0;
    const T ui = static_cast<T>(imax);
    const T vj = static_cast<T>(jmax);
    // Clamp in the floating domain first: the int conversion of a huge or
    // negative value would be undefined.
    // (written so that it compiles to min/max; NaN cannot reach here)
    u = u < ui ? u : ui;
    u = u > T(0) ? u : T(0);
    v = v < vj ? v : vj;
    v = v > T(0) ? v : T(0);
    i = static_cast<std::int32_t>(u);
    j = static_cast<std::int32_t>(v);
  }
}

/// The bounded walk from the guessed cell `hit` (slow path: the guessed cell
/// did not contain the point), then the rim rule.
template <typename Table>
STARCAL_COLD CellHit walk_to_cell(const Table& t, typename Table::Px x, typename Table::Px y, CellHit hit) {
  using Acc = LookupAcc<Table>;
  const std::int32_t nx = t.info.nx;
  const std::int32_t imax = nx - 2;
  const std::int32_t jmax = t.info.ny - 2;
  bool settled = false;
  bool blocked = false;
  for (std::int32_t step = 0; step <= common::kMaxLookupSteps; ++step) {
    // Edges of cell (i,j): left v(i,j), right v(i+1,j), bottom h(i,j), top h(i,j+1).
    const auto L = t.vedge(hit.j * nx + hit.i);
    const auto Rt = t.vedge(hit.j * nx + hit.i + 1);
    const auto B = t.hedge(hit.j * (nx - 1) + hit.i);
    const auto T = t.hedge((hit.j + 1) * (nx - 1) + hit.i);
    const Acc s_left = edge_line_side<Acc>(L, x, y);
    const Acc s_right = edge_line_side<Acc>(Rt, x, y);
    const Acc s_bottom = edge_line_side<Acc>(B, x, y);
    const Acc s_top = edge_line_side<Acc>(T, x, y);
    const std::int32_t di = (s_left > Acc(0)) ? -1 : ((s_right < Acc(0)) ? 1 : 0);
    const std::int32_t dj = (s_bottom < Acc(0)) ? -1 : ((s_top > Acc(0)) ? 1 : 0);
    std::int32_t ni = hit.i + di;
    std::int32_t nj = hit.j + dj;
    ni = ni < 0 ? 0 : (ni > imax ? imax : ni);
    nj = nj < 0 ? 0 : (nj > jmax ? jmax : nj);
    if (ni == hit.i && nj == hit.j) {
      settled = true;
      blocked = (di != 0) || (dj != 0);
      break;
    }
    if (step == common::kMaxLookupSteps) break;
    hit.i = ni;
    hit.j = nj;
  }
  hit.extrapolated = blocked || !settled;
  if (hit.extrapolated) {
    std::int32_t ci = 0;
    std::int32_t cj = 0;
    // Bounded by the compile-time capacity; only rim stars pay for it.
    for (std::int32_t c = 1; c + 1 < static_cast<std::int32_t>(Table::kMaxNx) && c <= imax; ++c) {
      ci += (t.col_mean_x[c] <= x) ? 1 : 0;
    }
    for (std::int32_t r = 1; r + 1 < static_cast<std::int32_t>(Table::kMaxNy) && r <= jmax; ++r) {
      cj += (t.row_mean_y[r] <= y) ? 1 : 0;
    }
    hit.i = ci;
    hit.j = cj;
  }
  hit.cell_index = hit.j * (nx - 1) + hit.i;
  return hit;
}

/// The cell of point (x, y) (measured centroid, px): the guessed cell when it
/// contains the point (the common case: two multiply-adds per edge), else the
/// bounded walk and the rim rule.
template <typename Table>
STARCAL_HOT_INLINE CellHit locate_cell(const Table& t, typename Table::Px x, typename Table::Px y);

/// A floating runtime's lookup in a mesh that needs the exact one
/// (TableInfo::exact_lookup): the fixed-point runtime's lookup on its
/// integers (exact_lookup_mesh.hpp), at the centroid truncated to Q16.
template <typename Table>
STARCAL_COLD CellHit locate_cell_exactly(const Table& t, typename Table::Px x, typename Table::Px y) {
  return locate_cell(t.exact_mesh, exact_lookup_q16(x), exact_lookup_q16(y));
}

template <typename Table>
STARCAL_HOT_INLINE CellHit locate_cell(const Table& t, typename Table::Px x, typename Table::Px y) {
  using Acc = LookupAcc<Table>;
  const std::int32_t nx = t.info.nx;
  if constexpr (!Table::Repr::kFixed) {
    if (t.info.exact_lookup != 0u) return locate_cell_exactly(t, x, y);
  }
  CellHit hit;
  guess_cell(t, x, y, hit.i, hit.j);
  const std::int32_t v = hit.j * nx + hit.i;
  const std::int32_t h = v - hit.j;  // j*(nx-1) + i
  const bool inside = !(edge_line_side<Acc>(t.vedge(v), x, y) > Acc(0)) &&
                      !(edge_line_side<Acc>(t.vedge(v + 1), x, y) < Acc(0)) &&
                      !(edge_line_side<Acc>(t.hedge(h), x, y) < Acc(0)) &&
                      !(edge_line_side<Acc>(t.hedge(h + nx - 1), x, y) > Acc(0));
  if (inside) {
    hit.cell_index = h;
    return hit;
  }
  return detail::walk_to_cell(t, x, y, hit);
}

/// Grid entry of an on-detector point (det_lo <= x < det_hi, likewise y); see
/// CoefficientTable::GridEntry. The bin index of an on-detector point is in
/// range by construction (build_lookup_grid); the final index is clamped to
/// the capacity all the same.
template <typename Table>
STARCAL_HOT_INLINE std::uint32_t grid_entry(const Table& t, typename Table::Px x, typename Table::Px y) {
  std::uint32_t bx = 0;
  std::uint32_t by = 0;
  if constexpr (Table::Repr::kFixed) {
    bx = static_cast<std::uint32_t>((static_cast<std::int64_t>(x) - t.grid_lo_x) >> (t.grid_kx + 16));
    by = static_cast<std::uint32_t>((static_cast<std::int64_t>(y) - t.grid_lo_y) >> (t.grid_ky + 16));
  } else {
    bx = static_cast<std::uint32_t>(static_cast<std::int32_t>((x - t.grid_lo_x) * t.grid_inv_wx));
    by = static_cast<std::uint32_t>(static_cast<std::int32_t>((y - t.grid_lo_y) * t.grid_inv_wy));
  }
  std::uint32_t k = by * static_cast<std::uint32_t>(t.grid_nx) + bx;
  constexpr std::uint32_t kLast = static_cast<std::uint32_t>(Table::kGridCapX * Table::kGridCapY - 1u);
  k = k < kLast ? k : kLast;
  return t.grid[k];
}

/// The cell of a split grid entry e (kGridSplit set) for the point (x, y):
/// `cell` on the positive side of the split edge, `cell + step` on the
/// negative side, kGridSlow on the edge itself (the exact lookup decides).
/// Branch-free, so that a batch loop can evaluate it for every star (for an
/// entry without the split bit it reads edge 0 and its answer is unused).
template <bool kPairLoads = false, typename Table>
STARCAL_HOT_INLINE std::uint32_t split_cell(const Table& t, std::uint32_t e, typename Table::Px x,
                                            typename Table::Px y) {
  using Acc = LookupAcc<Table>;
  const std::uint32_t k = e >> Table::kGridEdgeShift;
  const std::int32_t ki = static_cast<std::int32_t>(k);
  typename Table::Edge line{};
  load_pair<kPairLoads>(t.edge_ab, 2 * ki, line.a, line.b);
  line.c = t.edge_c[ki];
  const Acc side = edge_line_side<Acc>(line, x, y);
  // Selects by masks rather than ?: so that a vectorising compiler keeps the
  // whole function in registers (no branch, no masked load).
  const std::uint32_t horizontal = 0u - static_cast<std::uint32_t>(k >= static_cast<std::uint32_t>(Table::kHEdge0));
  const std::uint32_t step = (1u & ~horizontal) | (static_cast<std::uint32_t>(1 - t.info.nx) & horizontal);  // -(nx-1)
  const std::uint32_t negative = 0u - static_cast<std::uint32_t>(side < Acc(0));
  const std::uint32_t tie = 0u - static_cast<std::uint32_t>(side == Acc(0));
  const std::uint32_t picked = (e & Table::kGridCellMask) + (step & negative);
  return (picked & ~tie) | (Table::kGridSlow & tie);
}

/// The cell of an on-detector point from its grid entry: the cell index, or
/// kGridSlow when only the exact lookup (locate_cell) can tell. The status
/// flags of a resolved entry are (e >> kGridStatusShift) & 3.
template <typename Table>
STARCAL_HOT_INLINE std::uint32_t grid_cell(const Table& t, std::uint32_t e, typename Table::Px x,
                                           typename Table::Px y) {
  if ((e & Table::kGridSplit) != 0u) return split_cell(t, e, x, y);
  return e & Table::kGridCellMask;
}

/// The cell of point (x, y) whose grid entry is e (kGridSlow for a point off
/// the detector), adding its extrapolated / flagged-cell flags to st: the
/// grid's answer when it has one, else the exact lookup.
template <typename Table>
STARCAL_HOT_INLINE std::uint32_t cell_of(const Table& t, std::uint32_t e, typename Table::Px x, typename Table::Px y,
                                         common::StarStatus& st) {
  const std::uint32_t ci = grid_cell(t, e, x, y);
  if (ci != Table::kGridSlow) {
    st = static_cast<common::StarStatus>(st | ((e >> Table::kGridStatusShift) & 3u));
    return ci;
  }
  const CellHit hit = locate_cell(t, x, y);
  const std::uint32_t exact = static_cast<std::uint32_t>(hit.cell_index);
  if (hit.extrapolated) st = static_cast<common::StarStatus>(st | common::kStarExtrapolated);
  if (t.cell_flags[exact] != 0u) st = static_cast<common::StarStatus>(st | common::kStarFlaggedCell);
  return exact;
}

}  // namespace starcal::flight::detail
