// Building the lookup grid at load time (CoefficientTable::grid; the query
// side is cell_lookup.hpp). Bounded by the grid capacity and the mesh
// capacity; runs once per table load, never per star.
//
// A bin records cell c only when its rectangle, enlarged by 1/64 bin, lies
// inside c's four edge half-planes with a margin above the rounding of the
// edge test (exact in fixed point), and c and its neighbours are enabled:
// then every point the bin can receive satisfies c's edge tests and no other
// cell's (neighbours share the very same edge expressions), i.e. the exact
// point-in-quadrilateral search answers c, and so does locate_cell. A bin
// crossed by exactly one edge between two such cells records a split; a bin
// wholly outside the mesh records the rim cell (rim_bin_entry); every other
// bin sends its stars to the exact lookup (kGridSlow).
//
// How, in time linear in the bins plus the cells' edges per bin row: an
// edge's side is linear, so "the whole bin strictly on one side" is a test
// of the bin's one least corner, and along a bin row it holds for a
// half-line of bin columns, found with one division (edge_span). A cell's
// whole-cell bins in a row are the meet of its four edges' spans, a split's
// the meet of the six other edges of the two cells (fill_cell_row); a bin
// inside a cell's edges has its centre there, so this is what testing the
// cell of each bin's centre corner by corner gave, which the tests check
// (tests/flight/test_lookup_grid.cpp). The bins left over get the rim
// entry when they lie wholly outside the mesh (the rim-rule counts computed
// once per bin column and row, the mesh's bounding box tested first).
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "starcal/common/cell_flags.hpp"
#include "starcal/flight/cell_lookup.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/config.hpp"

namespace starcal::flight {

namespace detail {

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

/// Relative margin of the floating edge tests (edge_span_float).
inline constexpr double kGridEdgeTolerance = 1.1e-5;

/// Bins [lo, hi] of one grid row (lo > hi: none); 16 bits, as a grid row
/// has at most kGridCapX <= 129 bins.
struct BinSpan {
  std::int16_t lo;
  std::int16_t hi;
};
inline BinSpan make_span(std::int32_t lo, std::int32_t hi) {
  return BinSpan{static_cast<std::int16_t>(lo), static_cast<std::int16_t>(hi)};
}
inline BinSpan meet(BinSpan p, BinSpan q) {
  return BinSpan{p.lo > q.lo ? p.lo : q.lo, p.hi < q.hi ? p.hi : q.hi};
}

/// One row of grid bins: its enlarged y extent and, float/double only, the
/// largest |x| and |y| of any corner of the grid (for the edge tolerance).
template <typename Table>
struct GridRow {
  typename Table::Px y0, y1;
  typename Table::Px xmax, ymax;
  std::int32_t nbx;
};

/// Floating runtimes: the bins of the row whose enlarged rectangle has
/// sigma·side(e) > tol at every corner, tol = 1.1e-5·(|a|·xmax + |b|·ymax +
/// |c|), evaluated in double whatever the table's scalar. Why it is sound:
/// side is linear, so its least value over the rectangle is at the corner
/// picked by the signs of a and b, and the least corner passing means all
/// four pass; tol is at least the margin that covers the rounding of the
/// star-time edge test (1e-5 of the terms' magnitudes at the corner, which
/// |a|·xmax + |b|·ymax + |c| bounds anywhere on the grid), and the rounding
/// of this threshold's double arithmetic (a few 1e-16 of the same
/// magnitudes) is far below the other 0.1e-5.
template <typename Table>
inline BinSpan edge_span_float(const Table& t, const typename Table::Edge& e, int sign, const GridRow<Table>& row) {
  using D = double;
  const D s = static_cast<D>(sign);
  const D a = s * static_cast<D>(e.a), b = s * static_cast<D>(e.b), c = s * static_cast<D>(e.c);
  auto absv = [](D v) { return v < D(0) ? -v : v; };
  const D tol = kGridEdgeTolerance * (absv(a) * static_cast<D>(row.xmax) + absv(b) * static_cast<D>(row.ymax) + absv(c));
  const D k = b * static_cast<D>(b > D(0) ? row.y0 : row.y1) + c - tol;  // need a·x + k > 0 at the least corner
  if (a == D(0)) return k > D(0) ? make_span(0, row.nbx - 1) : make_span(0, -1);
  const D xt = -k / a;
  const D q0 = (xt - static_cast<D>(t.grid_lo_x)) * static_cast<D>(t.grid_inv_wx);
  const D lim = static_cast<D>(row.nbx + 2);
  if (a > D(0)) {
    // x0(b) = lo + (b - 1/64)·w > xt  <=>  b > q0 + 1/64
    D q = q0 + D(1) / D(64);
    q = q < -lim ? -lim : (q > lim ? lim : q);
    std::int32_t f = static_cast<std::int32_t>(q);
    f -= static_cast<D>(f) > q ? 1 : 0;  // floor
    return make_span(f + 1 > 0 ? f + 1 : 0, row.nbx - 1);
  }
  // x1(b) = lo + (b + 1 + 1/64)·w < xt  <=>  b < q0 - 1 - 1/64
  D q = q0 - D(1) - D(1) / D(64);
  q = q < -lim ? -lim : (q > lim ? lim : q);
  std::int32_t c_ = static_cast<std::int32_t>(q);
  c_ += static_cast<D>(c_) < q ? 1 : 0;  // ceil
  return make_span(0, c_ - 1 < row.nbx - 1 ? c_ - 1 : row.nbx - 1);
}

/// floor(n / d) for d > 0.
inline std::int64_t floor_div(std::int64_t n, std::int64_t d) {
  const std::int64_t q = n / d;
  return (q * d > n) ? q - 1 : q;
}

/// Fixed point: the same condition with tol = 0, exactly (sigma·side at the
/// least corner is P + Q·b in the bin index b; |a·x| < 2^61, |b·y| + |c| <
/// 2^62 as in edge_line_side, so P fits 63 bits; |Q| = |a|·2^(k+16) < 2^60).
template <typename Table>
inline BinSpan edge_span_fixed(const Table& t, const typename Table::Edge& e, int sign, const GridRow<Table>& row) {
  const std::int64_t a = sign * static_cast<std::int64_t>(e.a);
  const std::int64_t b = sign * static_cast<std::int64_t>(e.b);
  const std::int64_t c = sign * static_cast<std::int64_t>(e.c);
  const std::int64_t k = b * static_cast<std::int64_t>(b > 0 ? row.y0 : row.y1) + c;
  if (a == 0) return k > 0 ? make_span(0, row.nbx - 1) : make_span(0, -1);
  const std::int64_t w64 = static_cast<std::int64_t>(1) << (t.grid_kx + 10);  // 1/64 bin, Q16
  const std::int64_t lo = static_cast<std::int64_t>(t.grid_lo_x);
  const std::int64_t q = a * (w64 * 64);
  std::int64_t bound = 0;
  if (a > 0) {
    // a·(lo + (64b - 1)·w64) + k > 0  <=>  b > -p / q
    const std::int64_t p = a * (lo - w64) + k;
    bound = floor_div(-p, q) + 1;
    return make_span(bound > 0 ? static_cast<std::int32_t>(bound < row.nbx ? bound : row.nbx) : 0, row.nbx - 1);
  }
  // a·(lo + (64b + 65)·w64) + k > 0, a < 0  <=>  b < p / -q
  const std::int64_t p = a * (lo + 65 * w64) + k;
  bound = -floor_div(-p, -q) - 1;  // ceil(p / -q) - 1
  return make_span(0, bound < row.nbx - 1 ? static_cast<std::int32_t>(bound > -1 ? bound : -1) : row.nbx - 1);
}

template <typename Table>
inline BinSpan edge_span(const Table& t, const typename Table::Edge& e, int sign, const GridRow<Table>& row) {
  if constexpr (Table::Repr::kFixed) {
    return edge_span_fixed(t, e, sign, row);
  } else {
    return edge_span_float(t, e, sign, row);
  }
}

/// For one cell row j and one bin row: per cell i, the bins strictly inside
/// each of its four edges (left: right of v(i, j); right: left of v(i+1, j);
/// bottom: left of h(i, j); top: right of h(i, j+1)).
/// With, per cell, whether it and its neighbours are enabled and its grid
/// flag bit (the same for every bin row: computed once per cell row).
template <typename Table>
struct CellRowSpans {
  BinSpan left[Table::kMaxNx];
  BinSpan right[Table::kMaxNx];
  BinSpan bottom[Table::kMaxNx];
  BinSpan top[Table::kMaxNx];
  bool usable[Table::kMaxNx];
  std::uint32_t flag[Table::kMaxNx];
};

template <typename Table>
STARCAL_COLD void cell_row_spans(const Table& t, std::int32_t j, const GridRow<Table>& row, CellRowSpans<Table>& s) {
  const std::int32_t nx = t.info.nx;
  for (std::int32_t i = 0; i + 1 < nx && i + 1 < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
    const std::int32_t v = j * nx + i;
    const std::int32_t h = v - j;
    s.usable[i] = neighbourhood_enabled(t, i, j);
    s.flag[i] = grid_flag_bit(t, i, j);
    if (!s.usable[i]) continue;  // no span of this cell is read
    s.left[i] = edge_span(t, t.vedge(v), -1, row);
    s.right[i] = edge_span(t, t.vedge(v + 1), 1, row);
    s.bottom[i] = edge_span(t, t.hedge(h), 1, row);
    s.top[i] = edge_span(t, t.hedge(h + nx - 1), -1, row);
  }
}

/// Cell row j's node band [lo, hi] in y meets the bin row.
template <typename Table>
inline bool band_meets(const Table& t, std::int32_t j, const GridRow<Table>& row) {
  const auto lo = t.row_lo_y[j] < t.row_lo_y[j + 1] ? t.row_lo_y[j] : t.row_lo_y[j + 1];
  const auto hi = t.row_hi_y[j] > t.row_hi_y[j + 1] ? t.row_hi_y[j] : t.row_hi_y[j + 1];
  return !(hi < row.y0 || lo > row.y1);
}

/// Writes entry e into bins [s.lo, s.hi] of the row: always (whole-cell
/// entries, which no other cell's can contradict), or only over kGridSlow
/// (splits: a bin inside a cell takes the cell).
template <typename Table>
inline void write_span(Table& t, std::int32_t by, BinSpan s, typename Table::GridEntry e, bool over_slow_only) {
  for (std::int32_t bx = s.lo; bx <= s.hi && bx < static_cast<std::int32_t>(Table::kGridCapX); ++bx) {
    auto& g = t.grid[by * t.grid_nx + bx];
    if (!over_slow_only || g == Table::kGridSlow) g = e;
  }
}

/// Split entry across mesh edge `edge` with base cell (bi, bj) (left of a
/// vertical edge, above a horizontal one; see split_cell()).
template <typename Table>
inline typename Table::GridEntry split_entry(const Table& t, std::int32_t bi, std::int32_t bj, std::int32_t edge) {
  return static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(bj * (t.info.nx - 1) + bi) |
                                                grid_flag_bit(t, bi, bj) | Table::kGridSplit |
                                                (static_cast<std::uint32_t>(edge) << Table::kGridEdgeShift));
}

/// The whole-cell and split bins of cell row j in one bin row: a bin inside
/// cell c's four edges (c and its neighbours enabled) records c; a bin inside
/// the union of c and its right (or upper) neighbour n, crossing only the
/// edge between them (both neighbourhoods enabled, same flag), records the
/// split. `up`: the spans of cell row j + 1, or nullptr when it is not
/// reached by this bin row or does not exist.
template <typename Table>
inline void fill_cell_row(Table& t, std::int32_t by, std::int32_t j, const CellRowSpans<Table>& s,
                          const CellRowSpans<Table>* up) {
  const std::int32_t nx = t.info.nx;
  for (std::int32_t i = 0; i + 1 < nx && i + 1 < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
    if (!s.usable[i]) continue;
    const BinSpan lbt = meet(meet(s.left[i], s.bottom[i]), s.top[i]);
    const std::uint32_t flag = s.flag[i];
    write_span(t, by, meet(lbt, s.right[i]),
               static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(j * (nx - 1) + i) | flag), false);
    if (i + 2 < nx && s.usable[i + 1] && s.flag[i + 1] == flag) {
      const BinSpan n = meet(meet(s.right[i + 1], s.bottom[i + 1]), s.top[i + 1]);
      write_span(t, by, meet(lbt, n), split_entry(t, i, j, j * nx + i + 1), true);
    }
    if (up != nullptr && up->usable[i] && up->flag[i] == flag) {
      const BinSpan lrb = meet(meet(s.left[i], s.right[i]), s.bottom[i]);
      const BinSpan n = meet(meet(up->left[i], up->right[i]), up->top[i]);
      write_span(t, by, meet(lrb, n),
                 split_entry(t, i, j + 1, static_cast<std::int32_t>(Table::kHEdge0) + (j + 1) * (nx - 1) + i), true);
    }
  }
}

/// Rim-rule counts of the two x edges of every bin column (first, second)
/// and of the two y edges of every bin row: computed once per axis instead
/// of once per bin.
template <typename Table>
struct RimCounts {
  std::int16_t x0[Table::kGridCapX], x1[Table::kGridCapX];
  std::int16_t y0[Table::kGridCapY], y1[Table::kGridCapY];
};

template <typename Table>
inline std::int16_t rim_count(const typename Table::Px* means, std::int32_t last, std::int32_t cap,
                              typename Table::Px v) {
  std::int16_t n = 0;
  for (std::int32_t k = 1; k + 1 < cap && k <= last; ++k) n = static_cast<std::int16_t>(n + (means[k] <= v ? 1 : 0));
  return n;
}

template <typename Table>
STARCAL_COLD void rim_counts(const Table& t, RimCounts<Table>& r) {
  const std::int32_t cx = static_cast<std::int32_t>(Table::kMaxNx), cy = static_cast<std::int32_t>(Table::kMaxNy);
  for (std::int32_t b = 0; b < t.grid_nx && b < static_cast<std::int32_t>(Table::kGridCapX); ++b) {
    r.x0[b] = rim_count<Table>(t.col_mean_x, t.info.nx - 2, cx, grid_coord<Table>(t.grid_lo_x, t.grid_kx, b, -1));
    r.x1[b] = rim_count<Table>(t.col_mean_x, t.info.nx - 2, cx, grid_coord<Table>(t.grid_lo_x, t.grid_kx, b + 1, 1));
  }
  for (std::int32_t b = 0; b < t.grid_ny && b < static_cast<std::int32_t>(Table::kGridCapY); ++b) {
    r.y0[b] = rim_count<Table>(t.row_mean_y, t.info.ny - 2, cy, grid_coord<Table>(t.grid_lo_y, t.grid_ky, b, -1));
    r.y1[b] = rim_count<Table>(t.row_mean_y, t.info.ny - 2, cy, grid_coord<Table>(t.grid_lo_y, t.grid_ky, b + 1, 1));
  }
}

/// sigma·side(e) > tol at every corner of [x0, x1] x [y0, y1]: at the least
/// corner, with the tolerance of edge_span_float (0 in fixed point), in double.
template <typename Table>
inline bool rect_clear(const typename Table::Edge& e, int sign, typename Table::Px x0, typename Table::Px x1,
                       typename Table::Px y0, typename Table::Px y1, typename Table::Px xmax, typename Table::Px ymax) {
  using Acc = std::conditional_t<Table::Repr::kFixed, std::int64_t, double>;
  const Acc s = static_cast<Acc>(sign);
  const Acc a = s * static_cast<Acc>(e.a), b = s * static_cast<Acc>(e.b), c = s * static_cast<Acc>(e.c);
  const Acc v = a * static_cast<Acc>(a > Acc(0) ? x0 : x1) + b * static_cast<Acc>(b > Acc(0) ? y0 : y1) + c;
  if constexpr (Table::Repr::kFixed) {
    (void)xmax;
    (void)ymax;
    return v > 0;
  } else {
    auto absv = [](Acc q) { return q < Acc(0) ? -q : q; };
    return v > kGridEdgeTolerance * (absv(a) * static_cast<Acc>(xmax) + absv(b) * static_cast<Acc>(ymax) + absv(c));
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

/// The node bounding box of the whole mesh, and the largest |x|, |y| of the grid.
template <typename Table>
struct MeshBox {
  typename Table::Px lo_x, hi_x, lo_y, hi_y, xmax, ymax;
};

/// True when no cell can contain any point of the bin: the bin misses the
/// mesh's bounding box, or, for every cell whose node bounding box meets the
/// bin, one of its edges has the whole bin strictly outside, and no disabled
/// cell is nearby.
template <typename Table>
STARCAL_COLD bool bin_outside_mesh(const Table& t, const MeshBox<Table>& m, typename Table::Px x0, typename Table::Px x1,
                             typename Table::Px y0, typename Table::Px y1) {
  if (m.lo_x > x1 || m.hi_x < x0 || m.lo_y > y1 || m.hi_y < y0) return true;
  const std::int32_t nx = t.info.nx;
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
      if (!(rect_clear<Table>(t.vedge(a), 1, x0, x1, y0, y1, m.xmax, m.ymax) ||
            rect_clear<Table>(t.vedge(a + 1), -1, x0, x1, y0, y1, m.xmax, m.ymax) ||
            rect_clear<Table>(t.hedge(h), -1, x0, x1, y0, y1, m.xmax, m.ymax) ||
            rect_clear<Table>(t.hedge(h + nx - 1), 1, x0, x1, y0, y1, m.xmax, m.ymax))) {
        return false;
      }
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

/// Grid entry of bin (bx, by) that no cell's whole-cell or split span
/// took: the rim cell, extrapolated, when no cell can contain any point of
/// the bin (bin_outside_mesh) and every point of the bin gets the same
/// rim-rule index (no column / row mean within the bin), or a split across
/// the one threshold inside it. Then locate_cell answers that: a point in no
/// cell's four half-planes never settles, so it is flagged and given the
/// rim-rule cell. Otherwise kGridSlow (a bin whose centre lies in a cell is
/// never outside the mesh, so it stays kGridSlow here).
template <typename Table>
STARCAL_COLD typename Table::GridEntry rim_bin_entry(const Table& t, const MeshBox<Table>& m, const RimCounts<Table>& r,
                                               std::int32_t bx, std::int32_t by) {
  using Px = typename Table::Px;
  const std::int32_t c[4] = {r.x0[bx], r.x1[bx], r.y0[by], r.y1[by]};  // ci0, ci1, cj0, cj1
  // One rim-rule interval, or exactly one threshold inside the bin (a split
  // across that threshold line); more than one goes to the exact lookup.
  const bool col_split = c[1] == c[0] + 1 && c[2] == c[3];
  const bool row_split = c[3] == c[2] + 1 && c[0] == c[1];
  if ((c[0] != c[1] || c[2] != c[3]) && !col_split && !row_split) return Table::kGridSlow;
  const Px x0 = grid_coord<Table>(t.grid_lo_x, t.grid_kx, bx, -1), x1 = grid_coord<Table>(t.grid_lo_x, t.grid_kx, bx + 1, 1);
  const Px y0 = grid_coord<Table>(t.grid_lo_y, t.grid_ky, by, -1), y1 = grid_coord<Table>(t.grid_lo_y, t.grid_ky, by + 1, 1);
  if (!bin_outside_mesh(t, m, x0, x1, y0, y1)) return Table::kGridSlow;
  if (col_split || row_split) return rim_split_entry(t, x0, x1, y0, y1, c, col_split);
  const std::int32_t rim = c[2] * (t.info.nx - 1) + c[0];
  const std::uint32_t flagged = t.cell_flags[rim] != 0u ? Table::kGridFlagged : 0u;
  return static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(rim) | Table::kGridExtrapolated | flagged);
}

template <typename P>
inline P abs_px(P v) {
  return v < P(0) ? -v : v;
}

/// The mesh's node bounding box and the largest |x|, |y| of any grid corner.
template <typename Table>
STARCAL_COLD MeshBox<Table> mesh_box(const Table& t) {
  using Px = typename Table::Px;
  const std::int32_t nodes = t.info.nx * t.info.ny;
  MeshBox<Table> m{t.node_x[0], t.node_x[0], t.node_y[0], t.node_y[0], Px(0), Px(0)};
  for (std::int32_t k = 1; k < nodes && k < static_cast<std::int32_t>(Table::kMaxNodes); ++k) {
    m.lo_x = t.node_x[k] < m.lo_x ? t.node_x[k] : m.lo_x;
    m.hi_x = t.node_x[k] > m.hi_x ? t.node_x[k] : m.hi_x;
    m.lo_y = t.node_y[k] < m.lo_y ? t.node_y[k] : m.lo_y;
    m.hi_y = t.node_y[k] > m.hi_y ? t.node_y[k] : m.hi_y;
  }
  const Px xa = abs_px(grid_coord<Table>(t.grid_lo_x, t.grid_kx, 0, -1));
  const Px xb = abs_px(grid_coord<Table>(t.grid_lo_x, t.grid_kx, t.grid_nx, 1));
  const Px ya = abs_px(grid_coord<Table>(t.grid_lo_y, t.grid_ky, 0, -1));
  const Px yb = abs_px(grid_coord<Table>(t.grid_lo_y, t.grid_ky, t.grid_ny, 1));
  m.xmax = xa > xb ? xa : xb;
  m.ymax = ya > yb ? ya : yb;
  return m;
}

/// Load-time code, kept out of line (STARCAL_COLD) so that inlining it does
/// not use up the compiler's growth budget of a unit that also holds the
/// per-star path (seen on the Cortex-M7: correct_star stopped being inlined).
/// Whole-cell and split entries of bin row `by`, from the cell rows whose
/// band it meets (cell rows in ascending order; the spans of row j + 1 are
/// computed once and reused as row j's when the loop gets there).
template <typename Table>
STARCAL_COLD void fill_bin_row(Table& t, const MeshBox<Table>& m, std::int32_t by) {
  const GridRow<Table> row{grid_coord<Table>(t.grid_lo_y, t.grid_ky, by, -1),
                           grid_coord<Table>(t.grid_lo_y, t.grid_ky, by + 1, 1), m.xmax, m.ymax, t.grid_nx};
  CellRowSpans<Table> spans[2];
  std::int32_t have = -1;  // the cell row held in spans[cur], if any
  std::int32_t cur = 0;
  const std::int32_t jmax = t.info.ny - 2;
  for (std::int32_t j = 0; j <= jmax && j + 1 < static_cast<std::int32_t>(Table::kMaxNy); ++j) {
    if (!band_meets(t, j, row)) continue;
    if (have != j) cell_row_spans(t, j, row, spans[cur]);
    const bool up = j + 1 <= jmax && band_meets(t, j + 1, row);
    if (up) cell_row_spans(t, j + 1, row, spans[1 - cur]);
    fill_cell_row(t, by, j, spans[cur], up ? &spans[1 - cur] : nullptr);
    have = up ? j + 1 : -1;
    cur = up ? 1 - cur : cur;
  }
}

/// Builds the lookup grid (load time; bounded by the grid capacity) over
/// [grid_lo, grid_lo + span) per axis, span = the detector plus `margin_px`
/// on each side (0 unless the table corrects centroids before the lookup,
/// which can move an on-detector centroid that far off it).
template <typename Table>
inline void build_lookup_grid(Table& t, std::int32_t margin_px = 0) {
  using Px = typename Table::Px;
  build_band_extents(t);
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
  // Every bin starts with the exact lookup; the spans of the cells and their
  // shared edges claim whole-cell and split bins row by row; what is left
  // gets the rim entry when it lies wholly outside the mesh.
  const std::int32_t bins = t.grid_nx * t.grid_ny;
  for (std::int32_t k = 0; k < bins && k < static_cast<std::int32_t>(Table::kGridCapX * Table::kGridCapY); ++k) {
    t.grid[k] = Table::kGridSlow;
  }
  const detail::MeshBox<Table> box = detail::mesh_box(t);
  for (std::int32_t by = 0; by < t.grid_ny; ++by) detail::fill_bin_row(t, box, by);
  detail::RimCounts<Table> rim{};
  detail::rim_counts(t, rim);
  for (std::int32_t by = 0; by < t.grid_ny; ++by) {
    for (std::int32_t bx = 0; bx < t.grid_nx; ++bx) {
      auto& g = t.grid[by * t.grid_nx + bx];
      if (g == Table::kGridSlow) g = detail::rim_bin_entry(t, box, rim, bx, by);
    }
  }
}

}  // namespace detail

}  // namespace starcal::flight
