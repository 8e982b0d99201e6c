// The lookup grid builder as it stood before the span-based one
// (flight/include/starcal/flight/lookup_grid_builder.hpp): every bin tested
// corner by corner against the cell of its centre. Kept for the tests only,
// as the reference the new builder's grid is compared with
// (tests/flight/test_lookup_grid.cpp): identical in fixed point, and in
// float/double identical but for bins the new one leaves to the exact lookup.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/cell_flags.hpp"
#include "starcal/flight/cell_lookup.hpp"
#include "starcal/flight/coefficient_table.hpp"

namespace starcal::flight::reference_grid {

namespace detail {

// The lookup's own helpers (edge tests, the accumulator type, the hit).
using namespace starcal::flight::detail;

/// The x extent of each node column and the y extent of each node row, so
/// that a grid bin is tested only against the cells whose bands it meets.
template <typename Table>
inline void build_band_extents(Table& t) {
  using Px = typename Table::Px;
  const std::int32_t nx = t.info.nx;
  const std::int32_t ny = t.info.ny;
  for (std::int32_t i = 0; i < nx; ++i) {
    t.col_lo_x[i] = t.col_hi_x[i] = t.node_x[i];
    for (std::int32_t j = 1; j < ny; ++j) {
      const Px v = t.node_x[j * nx + i];
      t.col_lo_x[i] = v < t.col_lo_x[i] ? v : t.col_lo_x[i];
      t.col_hi_x[i] = v > t.col_hi_x[i] ? v : t.col_hi_x[i];
    }
  }
  for (std::int32_t j = 0; j < ny; ++j) {
    t.row_lo_y[j] = t.row_hi_y[j] = t.node_y[j * nx];
    for (std::int32_t i = 1; i < nx; ++i) {
      const Px v = t.node_y[j * nx + i];
      t.row_lo_y[j] = v < t.row_lo_y[j] ? v : t.row_lo_y[j];
      t.row_hi_y[j] = v > t.row_hi_y[j] ? v : t.row_hi_y[j];
    }
  }
}

/// Smallest bin 2^k px (k >= 0) with floor(dim / 2^k) + 1 bins within cap.
inline void pick_grid_bins(std::int32_t dim, std::int32_t cap, std::int32_t& k, std::int32_t& n) {
  k = 0;
  for (std::int32_t s = 0; s < 24; ++s) {  // bounded
    k = s;
    if ((dim >> s) + 1 <= cap) break;
  }
  n = (dim >> k) + 1;
}

/// lo + (b + sixty4ths/64) * 2^k px, in the table's Px (bin corners and the
/// 1/64-bin enlargement).
template <typename Table>
inline typename Table::Px grid_coord(typename Table::Px lo, std::int32_t k, std::int32_t b, std::int32_t sixty4ths) {
  using Px = typename Table::Px;
  if constexpr (Table::Repr::kFixed) {
    return static_cast<Px>(static_cast<std::int64_t>(lo) +
                           (static_cast<std::int64_t>(b) * 64 + sixty4ths) * (static_cast<std::int64_t>(1) << (k + 10)));
  } else {
    return static_cast<Px>(lo + static_cast<Px>(static_cast<std::int64_t>(b) * 64 + sixty4ths) *
                                    static_cast<Px>(static_cast<std::int64_t>(1) << k) / static_cast<Px>(64));
  }
}

/// Cell (i, j) enabled; cells beyond the mesh count as enabled.
template <typename Table>
inline bool cell_enabled(const Table& t, std::int32_t i, std::int32_t j) {
  const std::int32_t nx = t.info.nx;
  if (i < 0 || j < 0 || i > nx - 2 || j > t.info.ny - 2) return true;
  return (t.cell_flags[j * (nx - 1) + i] & common::kCellDisabled) == 0;
}

/// Cell (i, j) and its eight neighbours enabled.
template <typename Table>
inline bool neighbourhood_enabled(const Table& t, std::int32_t i, std::int32_t j) {
  bool ok = true;
  for (std::int32_t dj = -1; dj <= 1; ++dj) {
    for (std::int32_t di = -1; di <= 1; ++di) ok = ok && cell_enabled(t, i + di, j + dj);
  }
  return ok;
}

template <typename Table>
inline std::uint32_t grid_flag_bit(const Table& t, std::int32_t i, std::int32_t j) {
  return t.cell_flags[j * (t.info.nx - 1) + i] != 0u ? Table::kGridFlagged : 0u;
}

/// side > margin (sign = +1) or side < -margin (sign = -1) for one edge at
/// one point; the margin covers the rounding of the float/double edge test.
template <typename Table>
inline bool edge_clear(const typename Table::Edge& e, typename Table::Px px, typename Table::Px py, int sign) {
  using Acc = LookupAcc<Table>;
  const Acc v = edge_line_side<Acc>(e, px, py);
  Acc tol = Acc(0);
  if constexpr (!Table::Repr::kFixed) {
    auto absv = [](Acc a) { return a < Acc(0) ? -a : a; };
    tol = static_cast<Acc>(1e-5) * (absv(e.a * px) + absv(e.b * py) + absv(e.c));
  }
  return sign > 0 ? (v > tol) : (v < -tol);
}

/// Every corner of the bin strictly inside cell (i, j)'s edges, but for its
/// edge `skip` (0 left, 1 right, 2 bottom, 3 top; -1: all four).
template <typename Table>
inline bool bin_inside(const Table& t, std::int32_t i, std::int32_t j, const typename Table::Px* cxs,
                       const typename Table::Px* cys, std::int32_t skip) {
  const std::int32_t nx = t.info.nx;
  const std::int32_t v = j * nx + i;
  const std::int32_t h = v - j;
  bool ok = true;
  for (int c = 0; c < 4 && ok; ++c) {
    ok = (skip == 0 || edge_clear<Table>(t.vedge(v), cxs[c], cys[c], -1)) &&
         (skip == 1 || edge_clear<Table>(t.vedge(v + 1), cxs[c], cys[c], 1)) &&
         (skip == 2 || edge_clear<Table>(t.hedge(h), cxs[c], cys[c], 1)) &&
         (skip == 3 || edge_clear<Table>(t.hedge(h + nx - 1), cxs[c], cys[c], -1));
  }
  return ok;
}

/// Rim-rule indices of the bin's two x edges (ci0, ci1) and two y edges (cj0, cj1).
template <typename Table>
inline void rim_indices(const Table& t, typename Table::Px x0, typename Table::Px x1, typename Table::Px y0,
                        typename Table::Px y1, std::int32_t (&c)[4]) {
  const std::int32_t imax = t.info.nx - 2;
  const std::int32_t jmax = t.info.ny - 2;
  c[0] = c[1] = c[2] = c[3] = 0;
  for (std::int32_t k = 1; k + 1 < static_cast<std::int32_t>(Table::kMaxNx) && k <= imax; ++k) {
    c[0] += (t.col_mean_x[k] <= x0) ? 1 : 0;
    c[1] += (t.col_mean_x[k] <= x1) ? 1 : 0;
  }
  for (std::int32_t r = 1; r + 1 < static_cast<std::int32_t>(Table::kMaxNy) && r <= jmax; ++r) {
    c[2] += (t.row_mean_y[r] <= y0) ? 1 : 0;
    c[3] += (t.row_mean_y[r] <= y1) ? 1 : 0;
  }
}

template <typename P>
inline P min4(P p, P q, P r, P s) {
  P m = p < q ? p : q;
  m = m < r ? m : r;
  return m < s ? m : s;
}
template <typename P>
inline P max4(P p, P q, P r, P s) {
  P m = p > q ? p : q;
  m = m > r ? m : r;
  return m > s ? m : s;
}

/// True when no cell can contain any point of the bin: for every cell whose
/// node bounding box meets the bin, one of its edges has the whole bin
/// strictly outside, and no disabled cell is nearby.
template <typename Table>
inline bool bin_outside_mesh(const Table& t, typename Table::Px x0, typename Table::Px x1, typename Table::Px y0,
                             typename Table::Px y1) {
  const std::int32_t nx = t.info.nx;
  const typename Table::Px cxs[4] = {x0, x1, x0, x1};
  const typename Table::Px cys[4] = {y0, y0, y1, y1};
  const auto& X = t.node_x;
  const auto& Y = t.node_y;
  for (std::int32_t j = 0; j <= t.info.ny - 2; ++j) {
    // Row band of cells j (node rows j and j+1): a superset of every cell box.
    if ((t.row_hi_y[j] < y0 && t.row_hi_y[j + 1] < y0) || (t.row_lo_y[j] > y1 && t.row_lo_y[j + 1] > y1)) continue;
    for (std::int32_t i = 0; i <= nx - 2; ++i) {
      if ((t.col_hi_x[i] < x0 && t.col_hi_x[i + 1] < x0) || (t.col_lo_x[i] > x1 && t.col_lo_x[i + 1] > x1)) continue;
      const std::int32_t a = j * nx + i, b = a + 1, c = a + nx, d = a + nx + 1;
      if (min4(X[a], X[b], X[c], X[d]) > x1 || max4(X[a], X[b], X[c], X[d]) < x0 ||
          min4(Y[a], Y[b], Y[c], Y[d]) > y1 || max4(Y[a], Y[b], Y[c], Y[d]) < y0) {
        continue;  // bounding boxes apart
      }
      if ((t.cell_flags[j * (nx - 1) + i] & common::kCellDisabled) != 0) return false;
      const std::int32_t h = a - j;
      bool out_l = true, out_r = true, out_b = true, out_t = true;
      for (int k = 0; k < 4; ++k) {
        out_l = out_l && edge_clear<Table>(t.vedge(a), cxs[k], cys[k], 1);
        out_r = out_r && edge_clear<Table>(t.vedge(a + 1), cxs[k], cys[k], -1);
        out_b = out_b && edge_clear<Table>(t.hedge(h), cxs[k], cys[k], -1);
        out_t = out_t && edge_clear<Table>(t.hedge(h + nx - 1), cxs[k], cys[k], 1);
      }
      if (!(out_l || out_r || out_b || out_t)) return false;
    }
  }
  return true;
}

/// The split entry of a rim bin crossed by exactly one rim-rule threshold
/// (thresholds need not be sorted: the one between the bin's edges); both
/// rim cells must carry the same flags, since a split entry has one set.
template <typename Table>
inline typename Table::GridEntry rim_split_entry(const Table& t, typename Table::Px x0, typename Table::Px x1,
                                                 typename Table::Px y0, typename Table::Px y1,
                                                 const std::int32_t (&c)[4], bool col_split) {
  const std::int32_t nx = t.info.nx;
  const std::int32_t rim = c[2] * (nx - 1) + c[0];
  std::int32_t line = -1;
  std::int32_t base = rim;
  if (col_split) {
    for (std::int32_t k = 1; k + 1 < static_cast<std::int32_t>(Table::kMaxNx) && k <= nx - 2; ++k) {
      if (t.col_mean_x[k] > x0 && t.col_mean_x[k] <= x1) line = static_cast<std::int32_t>(Table::kMaxVEdges) + k;
    }
    // base: left of the line (side > 0), step +1
  } else {
    for (std::int32_t r = 1; r + 1 < static_cast<std::int32_t>(Table::kMaxNy) && r <= t.info.ny - 2; ++r) {
      if (t.row_mean_y[r] > y0 && t.row_mean_y[r] <= y1) line = static_cast<std::int32_t>(Table::kRowThreshold0) + r;
    }
    base = c[3] * (nx - 1) + c[0];  // above the line (side > 0), step -(nx-1)
  }
  const std::int32_t other = col_split ? rim + 1 : rim;
  if (line < 0 || (t.cell_flags[base] != 0u) != (t.cell_flags[other] != 0u)) return Table::kGridSlow;
  const std::uint32_t flagged = t.cell_flags[rim] != 0u ? Table::kGridFlagged : 0u;
  return static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(base) | Table::kGridExtrapolated |
                                                flagged | Table::kGridSplit |
                                                (static_cast<std::uint32_t>(line) << Table::kGridEdgeShift));
}

/// Grid entry of a bin [x0, x1] x [y0, y1] whose centre lies outside the
/// mesh: the rim cell, extrapolated, when no cell can contain any point of
/// the bin (bin_outside_mesh) and every point of the bin gets the same
/// rim-rule index (no column / row mean within the bin), or a split across
/// the one threshold inside it. Then locate_cell answers that: a point in no
/// cell's four half-planes never settles, so it is flagged and given the
/// rim-rule cell. Otherwise kGridSlow.
template <typename Table>
inline typename Table::GridEntry rim_bin_entry(const Table& t, typename Table::Px x0, typename Table::Px x1,
                                               typename Table::Px y0, typename Table::Px y1) {
  std::int32_t c[4] = {0, 0, 0, 0};  // ci0, ci1, cj0, cj1
  rim_indices(t, x0, x1, y0, y1, c);
  // One rim-rule interval, or exactly one threshold inside the bin (a split
  // across that threshold line); more than one goes to the exact lookup.
  const bool col_split = c[1] == c[0] + 1 && c[2] == c[3];
  const bool row_split = c[3] == c[2] + 1 && c[0] == c[1];
  if ((c[0] != c[1] || c[2] != c[3]) && !col_split && !row_split) return Table::kGridSlow;
  if (!bin_outside_mesh(t, x0, x1, y0, y1)) return Table::kGridSlow;
  if (col_split || row_split) return rim_split_entry(t, x0, x1, y0, y1, c, col_split);
  const std::int32_t rim = c[2] * (t.info.nx - 1) + c[0];
  const std::uint32_t flagged = t.cell_flags[rim] != 0u ? Table::kGridFlagged : 0u;
  return static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(rim) | Table::kGridExtrapolated | flagged);
}

/// Grid entry of a bin whose centre lies in cell `hit` (not extrapolated):
/// that cell, or a split across one of its edges, or kGridSlow.
template <typename Table>
inline typename Table::GridEntry inner_bin_entry(const Table& t, const CellHit& hit, const typename Table::Px* cxs,
                                                 const typename Table::Px* cys) {
  const std::int32_t nx = t.info.nx;
  if (!neighbourhood_enabled(t, hit.i, hit.j)) return Table::kGridSlow;
  if (bin_inside(t, hit.i, hit.j, cxs, cys, -1)) {
    return static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(hit.cell_index) |
                                                  grid_flag_bit(t, hit.i, hit.j));
  }
  // A split across one edge of the centre's cell: the neighbour n across
  // edge side `e` (0 left, 1 right, 2 bottom, 3 top), whose edge back to this
  // cell is side `back`.
  const std::int32_t di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1}, back[4] = {1, 0, 3, 2};
  for (std::int32_t e = 0; e < 4; ++e) {
    const std::int32_t ni = hit.i + di[e], nj = hit.j + dj[e];
    if (ni < 0 || nj < 0 || ni > nx - 2 || nj > t.info.ny - 2) continue;
    if (!neighbourhood_enabled(t, ni, nj) || grid_flag_bit(t, ni, nj) != grid_flag_bit(t, hit.i, hit.j)) continue;
    if (!bin_inside(t, hit.i, hit.j, cxs, cys, e) || !bin_inside(t, ni, nj, cxs, cys, back[e])) continue;
    // Base cell: left of a vertical edge (step +1), above a horizontal one
    // (step -(nx-1)); see split_cell().
    const std::int32_t bi = e == 0 ? ni : hit.i;
    const std::int32_t bj = e == 3 ? nj : hit.j;
    const std::int32_t edge =
        e < 2 ? bj * nx + bi + 1 : static_cast<std::int32_t>(Table::kHEdge0) + bj * (nx - 1) + bi;
    return static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(bj * (nx - 1) + bi) |
                                                  grid_flag_bit(t, hit.i, hit.j) | Table::kGridSplit |
                                                  (static_cast<std::uint32_t>(edge) << Table::kGridEdgeShift));
  }
  return Table::kGridSlow;
}

/// Grid entry of bin (bx, by).
template <typename Table>
inline typename Table::GridEntry grid_bin_entry(const Table& t, std::int32_t bx, std::int32_t by) {
  using Px = typename Table::Px;
  const Px x0 = grid_coord<Table>(t.grid_lo_x, t.grid_kx, bx, -1), x1 = grid_coord<Table>(t.grid_lo_x, t.grid_kx, bx + 1, 1);
  const Px y0 = grid_coord<Table>(t.grid_lo_y, t.grid_ky, by, -1), y1 = grid_coord<Table>(t.grid_lo_y, t.grid_ky, by + 1, 1);
  const Px xm = grid_coord<Table>(t.grid_lo_x, t.grid_kx, bx, 32), ym = grid_coord<Table>(t.grid_lo_y, t.grid_ky, by, 32);
  const CellHit hit = locate_cell(t, xm, ym);
  if (hit.extrapolated) return rim_bin_entry(t, x0, x1, y0, y1);
  const Px cxs[4] = {x0, x1, x0, x1};
  const Px cys[4] = {y0, y0, y1, y1};
  return inner_bin_entry(t, hit, cxs, cys);
}

}  // namespace detail

/// Builds the lookup grid (load time; bounded by the grid capacity) over
/// [grid_lo, grid_lo + span) per axis, span = the detector plus `margin_px`
/// on each side (0 unless the table corrects centroids before the lookup,
/// which can move an on-detector centroid that far off it).
template <typename Table>
inline void build_lookup_grid(Table& t, std::int32_t margin_px = 0) {
  using Px = typename Table::Px;
  detail::build_band_extents(t);
  const std::int32_t W = t.info.detector_width + 2 * margin_px;
  const std::int32_t H = t.info.detector_height + 2 * margin_px;
  if constexpr (Table::Repr::kFixed) {
    t.grid_lo_x = static_cast<Px>(t.det_lo_x - margin_px * Table::Repr::kOnePx);
    t.grid_lo_y = static_cast<Px>(t.det_lo_y - margin_px * Table::Repr::kOnePx);
  } else {
    t.grid_lo_x = static_cast<Px>(t.det_lo_x - static_cast<Px>(margin_px));
    t.grid_lo_y = static_cast<Px>(t.det_lo_y - static_cast<Px>(margin_px));
  }
  detail::pick_grid_bins(W, static_cast<std::int32_t>(Table::kGridCapX), t.grid_kx, t.grid_nx);
  detail::pick_grid_bins(H, static_cast<std::int32_t>(Table::kGridCapY), t.grid_ky, t.grid_ny);
  // Always within the capacity: W, H <= 65535 and a capacity of >= 16 bins.
  static_assert(Table::kGridCapX >= 16u && Table::kGridCapY >= 16u, "grid capacity");
  if constexpr (!Table::Repr::kFixed) {
    t.grid_inv_wx = Px(1) / static_cast<Px>(static_cast<std::int64_t>(1) << t.grid_kx);
    t.grid_inv_wy = Px(1) / static_cast<Px>(static_cast<std::int64_t>(1) << t.grid_ky);
  }
  for (std::int32_t by = 0; by < t.grid_ny; ++by) {
    for (std::int32_t bx = 0; bx < t.grid_nx; ++bx) t.grid[by * t.grid_nx + bx] = detail::grid_bin_entry(t, bx, by);
  }
}

}  // namespace starcal::flight::reference_grid
