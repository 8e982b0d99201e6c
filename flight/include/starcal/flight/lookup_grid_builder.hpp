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
// wholly outside the mesh records the rim cell (rim_entry); every other
// bin sends its stars to the exact lookup (kGridSlow).
//
// How, in time linear in the bins plus the cells' edges per bin row: an
// edge's side is linear, so "the whole bin strictly on one side" is a test
// of the bin's one least corner, and along a bin row it holds for a
// half-line of bin columns (edge_span). Each edge is converted once per cell
// row, in integers, into its side per 1/64 bin (EdgeBins: exact in fixed
// point, a lower bound with the tolerance folded in for float/double), so a
// bin's test is one integer multiply-add and a floating table pays no float
// arithmetic per bin row (soft float on a processor without an FPU). A
// half-line's end moves little from one bin row to the next: it is checked
// where it was, and searched for only when it moved (first_clear). A cell's
// whole-cell bins in a row are the meet of its four edges' spans, a split's
// the meet of the six other edges of the two cells (fill_cell_row); a bin
// inside a cell's edges has its centre there, so this is what testing the
// cell of each bin's centre corner by corner gave, which the tests check
// (tests/flight/test_lookup_grid.cpp). The bins left over get the rim
// entry when they lie wholly outside the mesh (rim_bin_row: the rim-rule
// counts made once per bin column and row; a bin beyond the bins the met
// cell rows' node boxes reach needs no cell; the others are tested against
// the cells of the cached rows in integers).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "starcal/common/byte_order.hpp"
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
    // 32-bit integers (|b| <= kGridCap + 3, k <= 23): converting a 64-bit one
    // is a library call on a 32-bit processor; the value is the same.
    return static_cast<Px>(lo + static_cast<Px>(b * 64 + sixty4ths) * static_cast<Px>(std::int32_t{1} << k) /
                                    static_cast<Px>(64));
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

/// Relative margin of the floating edge tests (edge_bins_float).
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

template <typename P>
inline P abs_px(P v) {
  return v < P(0) ? -v : v;
}

/// The node bounding box of the whole mesh, and the largest |x|, |y| of the grid.
template <typename Table>
struct MeshBox {
  typename Table::Px lo_x, hi_x, lo_y, hi_y, xmax, ymax;
};

/// The mesh's node bounding box and the largest |x|, |y| of any grid corner.
template <typename Table>
STARCAL_OUT_OF_LINE MeshBox<Table> mesh_box(const Table& t) {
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

/// One mesh edge in grid units, so that testing a whole bin against it is
/// integer arithmetic. For sign s (+1: the edge's positive side, -1: its
/// negative side) and bin (bx, by),
///   L = s·64·(alpha·bx + beta·by) + (s > 0 ? k_pos : k_neg)
/// is, times a positive scale S, a lower bound on s·side(e) less the edge
/// tolerance over the bin's rectangle enlarged by 1/64 bin: alpha and beta
/// are a and b times S per 1/64 bin, and k_pos, k_neg hold s·side at the
/// grid origin, the offset of the least corner (side is linear, so its least
/// value over the rectangle is at the corner picked by the signs of s·a and
/// s·b: 1/64 bin below the bin or 65/64 above its low edge) and the
/// tolerance. L > 0 means every point the bin can receive is strictly on
/// the s side. Fixed point: S = 1 and L is exactly the old corner test, so
/// the grid is the same; float/double: see edge_bins_float. Kept as
/// alpha64 = 64·alpha and beta64 = 64·beta, L's steps per bin column and
/// row, so that the span search multiplies once per test and never shifts.
struct EdgeBins {
  std::int64_t alpha64;
  std::int64_t beta64;
  std::int64_t k_pos;
  std::int64_t k_neg;
};

inline EdgeBins edge_bins_from(std::int64_t alpha, std::int64_t beta, std::int64_t gamma, std::int64_t tau) {
  const std::int64_t ua = alpha < 0 ? -alpha : alpha;
  const std::int64_t ub = beta < 0 ? -beta : beta;
  // s·alpha > 0: least corner 1/64 bin below the bin (-|alpha|); s·alpha < 0: 65/64 above (-65·|alpha|).
  const std::int64_t k_pos = gamma - tau - ua * (alpha > 0 ? 1 : 65) - ub * (beta > 0 ? 1 : 65);
  const std::int64_t k_neg = -gamma - tau - ua * (alpha < 0 ? 1 : 65) - ub * (beta < 0 ? 1 : 65);
  return EdgeBins{alpha * 64, beta * 64, k_pos, k_neg};
}

/// Fixed point: a·x + b·y + c at x = lo_x + (64·bx + d)·2^(k+10) (Q16) is
/// a·lo_x + b·lo_y + c + a·2^(k+10)·(64·bx + d) + ...: exact in int64 (|a·x|
/// < 2^61, |b·y| + |c| < 2^62 as in edge_line_side; |alpha| = |a|·2^(k+10)).
template <typename Table>
inline EdgeBins edge_bins_fixed(const Table& t, const typename Table::Edge& e) {
  const std::int64_t a = static_cast<std::int64_t>(e.a), b = static_cast<std::int64_t>(e.b);
  const std::int64_t gamma = a * static_cast<std::int64_t>(t.grid_lo_x) + b * static_cast<std::int64_t>(t.grid_lo_y) +
                             static_cast<std::int64_t>(e.c);
  return edge_bins_from(a * (static_cast<std::int64_t>(1) << (t.grid_kx + 10)),
                        b * (static_cast<std::int64_t>(1) << (t.grid_ky + 10)), gamma, 0);
}

/// The rounding slack of edge_bins_float in units of S: truncating alpha,
/// beta, the origin term and the tolerance to integers errs by less than 1
/// each, times |64·bx + d| <= 64·nbx + 1 (and likewise y), 65 and 1.
inline std::int64_t edge_bins_slack(std::int32_t nbx, std::int32_t nby) {
  return 64 * (static_cast<std::int64_t>(nbx) + nby) + 132;
}

/// static_cast<std::int64_t>(v) for |v| < 2^63, from the bits: on a 32-bit
/// processor the cast is a library call costing as much as the rest of an
/// edge's conversion (edge_bins_float converts four values per edge).
inline std::int64_t trunc_i64(double v) {
  const std::uint64_t u = common::f64_bits(v);
  const std::int32_t e = static_cast<std::int32_t>((u >> 52) & 0x7FFu) - 1075;  // v = ±m·2^e, m < 2^53
  if (e < -52) return 0;  // |v| < 1 (zero and subnormals included)
  const std::uint64_t m = (u & 0xFFFFFFFFFFFFFull) | (std::uint64_t{1} << 52);
  const std::uint64_t mag = e >= 0 ? m << (e < 10 ? e : 10) : m >> -e;
  const std::int64_t r = static_cast<std::int64_t>(mag);
  return (u >> 63) != 0u ? -r : r;
}

/// 2^(p - ex) for the ex with 2^(ex-1) <= mag < 2^ex (frexp's exponent):
/// from the bits for a normal mag and a normal result, else by ldexp.
inline double pow2_scale_below(double mag, std::int32_t p) {
  const std::int32_t biased = static_cast<std::int32_t>((common::f64_bits(mag) >> 52) & 0x7FFu);
  const std::int32_t ex = biased - 1022;
  const std::int32_t out = p - ex + 1023;
  if (biased == 0 || biased == 0x7FF || out <= 0 || out >= 0x7FF) {
    int fe = 0;
    static_cast<void>(std::frexp(mag, &fe));
    return std::ldexp(1.0, p - fe);
  }
  return common::f64_from_bits(static_cast<std::uint64_t>(out) << 52);
}

/// Floating runtimes, once per edge and load: S = 2^p with mag·S < 2^50,
/// mag = |a|·xmax + |b|·ymax + |c| (xmax, ymax: the largest |x|, |y| of any
/// grid corner, so mag bounds the terms of side anywhere on the grid), and
/// the tolerance tau = 1.1e-5·mag·S plus the rounding slack. Why L > 0 is
/// sound: scaling by a power of two is exact, every truncation errs by less
/// than the slack accounts for, so L > 0 implies s·side > 1.1e-5·mag at
/// every corner less the double rounding of mag and of the origin term (a
/// few 1e-16·mag); that is above 1e-5·mag, the margin that covers the
/// rounding of the star-time edge test (a few 1e-7 of the same magnitudes in
/// float). All values stay below 2^60 (|alpha|·64·nbx <= 2·|a|·xmax·S).
/// A non-finite or zero (or below 1e-300) magnitude gives an edge no bin is
/// ever clear of.
template <typename Table>
inline EdgeBins edge_bins_float(const Table& t, const typename Table::Edge& e, const MeshBox<Table>& m,
                                std::int64_t slack) {
  using D = double;
  const D a = static_cast<D>(e.a), b = static_cast<D>(e.b), c = static_cast<D>(e.c);
  const D mag = abs_px(a) * static_cast<D>(m.xmax) + abs_px(b) * static_cast<D>(m.ymax) + abs_px(c);
  if (!(mag < D(1e300) && mag > D(1e-300))) return EdgeBins{0, 0, -1, -1};
  const D scale = pow2_scale_below(mag, 50);  // S; times bin / 64 = 2^(k - 6) exactly
  const D origin = a * static_cast<D>(t.grid_lo_x) + b * static_cast<D>(t.grid_lo_y) + c;
  return edge_bins_from(trunc_i64(a * (scale * static_cast<D>(std::int32_t{1} << t.grid_kx) / D(64))),
                        trunc_i64(b * (scale * static_cast<D>(std::int32_t{1} << t.grid_ky) / D(64))),
                        trunc_i64(origin * scale), trunc_i64(kGridEdgeTolerance * mag * scale) + 1 + slack);
}

template <typename Table>
inline EdgeBins edge_bins(const Table& t, const typename Table::Edge& e, const MeshBox<Table>& m, std::int64_t slack) {
  if constexpr (Table::Repr::kFixed) {
    static_cast<void>(m);
    static_cast<void>(slack);
    return edge_bins_fixed(t, e);
  } else {
    return edge_bins_float(t, e, m, slack);
  }
}

/// The whole enlarged bin (bx, by) strictly on the `sign` side of the edge.
inline bool bin_clear(const EdgeBins& l, int sign, std::int32_t bx, std::int32_t by) {
  const std::int64_t d = l.alpha64 * bx + l.beta64 * by;
  return (sign > 0 ? d : -d) + (sign > 0 ? l.k_pos : l.k_neg) > 0;
}

/// first_clear without a usable guess: one step either way of `guess`, then
/// both ends (a flat edge's rows are mostly all or nothing), then a bounded
/// bisection.
inline std::int32_t first_clear_search(std::int64_t slope, std::int64_t r, std::int32_t n, std::int32_t guess) {
  auto clear = [slope, r](std::int32_t b) { return slope * b + r > 0; };
  if (guess > 0 && guess <= n && clear(guess - 1) && (guess == 1 || !clear(guess - 2))) return guess - 1;
  if (guess >= 0 && guess < n && !clear(guess) && (guess + 1 == n || clear(guess + 1))) return guess + 1;
  if (clear(0)) return 0;
  if (!clear(n - 1)) return n;
  std::int32_t lo = 1, hi = n - 1;  // the answer is in [lo, hi]
  for (std::int32_t it = 0; it < 16 && lo < hi; ++it) {  // n <= kGridCapX < 2^16
    const std::int32_t mid = lo + (hi - lo) / 2;
    if (clear(mid)) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return lo;
}

/// The least b in [0, n] with b == n or slope·b + r > 0 (slope > 0, so the
/// condition holds from some b on; n >= 1). `guess`: a likely answer (this
/// edge's in the previous bin row: a steep edge's boundary moves little from
/// row to row), or -1; checked first.
STARCAL_HOT_INLINE std::int32_t first_clear(std::int64_t slope, std::int64_t r, std::int32_t n, std::int32_t guess) {
  if (guess >= 0 && guess <= n) {
    const std::int64_t before = slope * (guess - 1) + r;  // one product for both tests
    const bool at = guess == n || before + slope > 0;
    const bool below = guess > 0 && before > 0;
    if (at && !below) return guess;
  }
  return first_clear_search(slope, r, n, guess);
}

/// The bins of row `by` (of nbx) whose whole enlarged rectangle is strictly
/// on the `Sign` side of the edge: a half-line of columns, as L is linear in
/// bx. `prev`: the same span in an earlier bin row, if `have_prev`.
template <int Sign>
STARCAL_HOT_INLINE BinSpan edge_span(const EdgeBins& l, std::int32_t by, std::int32_t nbx, BinSpan prev, bool have_prev) {
  const std::int64_t slope = Sign > 0 ? l.alpha64 : -l.alpha64;  // per bin column
  const std::int64_t rise = l.beta64 * by;
  const std::int64_t r = Sign > 0 ? rise + l.k_pos : l.k_neg - rise;
  if (slope == 0) return r > 0 ? make_span(0, nbx - 1) : make_span(0, -1);
  if (slope > 0) return make_span(first_clear(slope, r, nbx, have_prev ? prev.lo : -1), nbx - 1);
  // Decreasing in bx: mirrored, b' = nbx - 1 - bx.
  const std::int32_t m = first_clear(-slope, r + slope * (nbx - 1), nbx, have_prev ? nbx - 1 - prev.hi : -1);
  return make_span(0, nbx - 1 - m);
}

/// The bins whose enlarged extent on one axis can meet coordinate v: from
/// bin_reach(.., false) (the first whose high end grid_coord(b + 1, +1) is
/// >= v) to bin_reach(.., true) (the last whose low end grid_coord(b, -1) is
/// <= v), both monotone in v; clamped to [-2, n + 1]. Exactly what comparing
/// v with grid_coord gives: in fixed point by shifts; in float/double from
/// u = (v - lo)/w the bound ceil(u - 65/64) (or floor(u + 1/64)) taken 1/64
/// bin wider, which covers the rounding of u (below 2^-24·|u|, |u| <= n + 4
/// after the clamp that also catches a NaN), so it is the answer or one bin
/// beyond it, and one comparison with grid_coord decides.
template <typename Table>
inline std::int32_t bin_reach(typename Table::Px lo, std::int32_t k, typename Table::Px inv_w, std::int32_t n,
                              typename Table::Px v, bool high) {
  std::int64_t b = 0;
  if constexpr (Table::Repr::kFixed) {
    static_cast<void>(inv_w);
    const std::int64_t d = static_cast<std::int64_t>(v) - static_cast<std::int64_t>(lo);  // Q16
    auto floor_shift = [](std::int64_t q, std::int32_t s) {
      return q >= 0 ? q >> s : -((-q + (static_cast<std::int64_t>(1) << s) - 1) >> s);
    };
    if (high) {
      b = floor_shift(floor_shift(d, k + 10) + 1, 6);  // 64·b - 1 <= floor(d / w64)
    } else {
      b = -floor_shift(-(-floor_shift(-d, k + 10) - 65), 6);  // 64·b + 65 >= ceil(d / w64)
    }
  } else {
    using Px = typename Table::Px;
    Px u = (v - lo) * inv_w;  // inv_w = 2^-k exactly
    u = u >= Px(-4) ? u : Px(-4);  // also a NaN
    u = u <= static_cast<Px>(n + 4) ? u : static_cast<Px>(n + 4);
    // high: floor(u + 2/64); low: ceil(u - 66/64) = -floor(66/64 - u)
    const Px q = high ? u + Px(2) / Px(64) : Px(66) / Px(64) - u;
    std::int32_t f = static_cast<std::int32_t>(q);
    f -= static_cast<Px>(f) > q ? 1 : 0;  // floor
    std::int32_t c = high ? f : -f;
    if (c >= -3 && c <= n + 2) {
      if (high) {
        c -= grid_coord<Table>(lo, k, c, -1) <= v ? 0 : 1;
      } else {
        c += grid_coord<Table>(lo, k, c + 1, 1) >= v ? 0 : 1;
      }
    }
    b = c;
  }
  b = b < -2 ? -2 : (b > n + 1 ? n + 1 : b);
  return static_cast<std::int32_t>(b);
}

/// Everything a cell row needs while bin rows are filled, prepared once per
/// cell row (prep_cell_row) and kept while the bin rows meeting its band
/// are filled: its edges in grid units (left/right vertical edges v(i, j),
/// bottom h(i, j), top h(i, j + 1)), per cell whether it and its neighbours
/// are enabled, its grid flag bit and the bins its node bounding box can
/// meet (bx0..bx1, by0..by1), the hull of those in x; and the spans of the
/// bin row `by` (per cell, the bins strictly inside each of its four
/// edges: left: right of v(i, j); right: left of v(i+1, j); bottom: above
/// h(i, j); top: below h(i, j+1)).
template <typename Table>
struct CellRowCache {
  std::int32_t j = -1;   ///< the cell row held, -1: none
  std::int32_t by = -1;  ///< the bin row of the spans, -1: none yet
  std::int32_t hull_lo = 0, hull_hi = -1;
  EdgeBins v[Table::kMaxNx];
  EdgeBins hb[Table::kMaxNx];
  EdgeBins ht[Table::kMaxNx];
  std::int16_t bx0[Table::kMaxNx], bx1[Table::kMaxNx], by0[Table::kMaxNx], by1[Table::kMaxNx];
  std::int16_t upper_reach[Table::kMaxNx][4];  ///< node_reach of node row j + 1 (row j + 1's lower row)
  BinSpan left[Table::kMaxNx];
  BinSpan right[Table::kMaxNx];
  BinSpan bottom[Table::kMaxNx];
  BinSpan top[Table::kMaxNx];
  bool usable[Table::kMaxNx];
  std::uint32_t flag[Table::kMaxNx];
};

/// The per-load constants of the build: the mesh box, the rounding slack of
/// the float edges, per cell row the bin rows its node band can meet, and
/// the bins that meet the mesh's inner box (inner_bins).
template <typename Table>
struct GridBuild {
  MeshBox<Table> box;
  std::int64_t slack;
  std::int16_t band_lo[Table::kMaxNy];
  std::int16_t band_hi[Table::kMaxNy];
  BinSpan inner_x, inner_y;
};

/// The bins [lo, hi] of one axis (n bins) whose extent meets the open
/// interval (a, b): lo > hi when none.
template <typename Table>
inline BinSpan bins_meeting(typename Table::Px grid_lo, std::int32_t k, std::int32_t n, std::int32_t cap,
                            typename Table::Px a, typename Table::Px b) {
  std::int32_t lo = 0, hi = -1;
  for (std::int32_t i = 0; i < n && i < cap; ++i) {  // bounded by the grid capacity
    const bool meets = grid_coord<Table>(grid_lo, k, i + 1, 0) > a && grid_coord<Table>(grid_lo, k, i, 0) < b;
    if (meets && hi < lo) lo = i;
    if (meets) hi = i;
  }
  return make_span(lo, hi);
}

/// The bins that meet the mesh's inner box, (max x of the first node
/// column, min x of the last) x (max y of the first node row, min y of the
/// last). No such bin lies outside the mesh: a point p of the open box has
/// the whole first column to its left, the last to its right, the first row
/// below and the last above, so a ray from p to the left crosses the mesh
/// border only on the first column, an odd number of times (that column
/// runs from below p to above it). The border then winds around p, so
/// does the border of some cell, and p is inside that cell's node bounding
/// box and, for an enabled cell (convex), inside the cell: bin_outside_mesh
/// would answer false for every bin holding such a p, and the rim pass
/// skips them without asking (most of the bins it is left are on edges
/// inside the mesh).
template <typename Table>
inline void inner_bins(const Table& t, GridBuild<Table>& g) {
  const std::int32_t nx = t.info.nx, ny = t.info.ny;
  g.inner_x = bins_meeting<Table>(t.grid_lo_x, t.grid_kx, t.grid_nx, static_cast<std::int32_t>(Table::kGridCapX),
                                  t.col_hi_x[0], t.col_lo_x[nx - 1]);
  g.inner_y = bins_meeting<Table>(t.grid_lo_y, t.grid_ky, t.grid_ny, static_cast<std::int32_t>(Table::kGridCapY),
                                  t.row_hi_y[0], t.row_lo_y[ny - 1]);
}

template <typename Table>
inline bool band_meets(const GridBuild<Table>& g, std::int32_t j, std::int32_t by) {
  return by >= g.band_lo[j] && by <= g.band_hi[j];
}

/// The bin ranges a node's x and y can reach (bin_reach): x low, x high, y low, y high.
template <typename Table>
inline void node_reach(const Table& t, std::int32_t k, std::int16_t (&r)[4]) {
  r[0] = static_cast<std::int16_t>(bin_reach<Table>(t.grid_lo_x, t.grid_kx, t.grid_inv_wx, t.grid_nx, t.node_x[k], false));
  r[1] = static_cast<std::int16_t>(bin_reach<Table>(t.grid_lo_x, t.grid_kx, t.grid_inv_wx, t.grid_nx, t.node_x[k], true));
  r[2] = static_cast<std::int16_t>(bin_reach<Table>(t.grid_lo_y, t.grid_ky, t.grid_inv_wy, t.grid_ny, t.node_y[k], false));
  r[3] = static_cast<std::int16_t>(bin_reach<Table>(t.grid_lo_y, t.grid_ky, t.grid_inv_wy, t.grid_ny, t.node_y[k], true));
}

/// The bin ranges of each cell of the cell row: min and max of its four
/// nodes' reaches (monotone, so this is the reach of the node bounding box),
/// and their hull in x.
template <typename Table>
inline void cell_reaches(const Table& t, std::int32_t j, CellRowCache<Table>& c, const CellRowCache<Table>& other) {
  const std::int32_t nx = t.info.nx;
  std::int16_t lower[Table::kMaxNx][4];  // node row j; row j + 1 in c.upper_reach
  std::int16_t (&upper)[Table::kMaxNx][4] = c.upper_reach;
  const bool below = other.j >= 0 && other.j == j - 1;  // its upper row is this one's lower row
  for (std::int32_t i = 0; i < nx && i < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
    if (below) {
      for (int k = 0; k < 4; ++k) lower[i][k] = other.upper_reach[i][k];
    } else {
      node_reach(t, j * nx + i, lower[i]);
    }
    node_reach(t, (j + 1) * nx + i, upper[i]);
  }
  c.hull_lo = t.grid_nx + 1;
  c.hull_hi = -2;
  for (std::int32_t i = 0; i + 1 < nx && i + 1 < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
    const std::int16_t* q[4] = {lower[i], lower[i + 1], upper[i], upper[i + 1]};
    std::int16_t r[4] = {q[0][0], q[0][1], q[0][2], q[0][3]};
    for (std::int32_t k = 1; k < 4; ++k) {
      r[0] = q[k][0] < r[0] ? q[k][0] : r[0];
      r[1] = q[k][1] > r[1] ? q[k][1] : r[1];
      r[2] = q[k][2] < r[2] ? q[k][2] : r[2];
      r[3] = q[k][3] > r[3] ? q[k][3] : r[3];
    }
    c.bx0[i] = r[0];
    c.bx1[i] = r[1];
    c.by0[i] = r[2];
    c.by1[i] = r[3];
    c.hull_lo = r[0] < c.hull_lo ? r[0] : c.hull_lo;
    c.hull_hi = r[1] > c.hull_hi ? r[1] : c.hull_hi;
  }
}

/// Prepares cache c for cell row j. A horizontal edge is the top of one cell
/// row and the bottom of the next: taken from the other slot when it holds
/// the neighbouring row.
template <typename Table>
STARCAL_OUT_OF_LINE void prep_cell_row(const Table& t, const GridBuild<Table>& g, std::int32_t j, CellRowCache<Table>& c,
                                const CellRowCache<Table>& other) {
  const std::int32_t nx = t.info.nx;
  const bool below = other.j >= 0 && other.j == j - 1, above = other.j >= 0 && other.j == j + 1;
  c.j = j;
  c.by = -1;
  for (std::int32_t i = 0; i < nx && i < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
    c.v[i] = edge_bins(t, t.vedge(j * nx + i), g.box, g.slack);
  }
  for (std::int32_t i = 0; i + 1 < nx && i + 1 < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
    const std::int32_t h = j * (nx - 1) + i;
    c.hb[i] = below ? other.ht[i] : edge_bins(t, t.hedge(h), g.box, g.slack);
    c.ht[i] = above ? other.hb[i] : edge_bins(t, t.hedge(h + nx - 1), g.box, g.slack);
    c.usable[i] = neighbourhood_enabled(t, i, j);
    c.flag[i] = grid_flag_bit(t, i, j);
  }
  cell_reaches(t, j, c, other);
}

/// The spans of the usable cells of the cached cell row for bin row `by`,
/// each edge's boundary guessed from the row before.
template <typename Table>
STARCAL_OUT_OF_LINE void cell_row_spans(const Table& t, std::int32_t by, CellRowCache<Table>& c) {
  const std::int32_t nx = t.info.nx, nbx = t.grid_nx;
  const bool have = c.by >= 0;
  for (std::int32_t i = 0; i + 1 < nx && i + 1 < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
    if (!c.usable[i]) continue;  // no span of this cell is read
    if (!have) {
      // The first bin row of this cell row: guess the spans from the bins
      // of the cell's node box (its left edge starts the bins inside it,
      // its right edge ends them), a bin or so off for a steep edge, which
      // is where a search would cost most. Any guess gives the same spans.
      const BinSpan inside = make_span(c.bx0[i] + 1, c.bx1[i] - 1);
      c.left[i] = c.right[i] = c.bottom[i] = c.top[i] = inside;
    }
    c.left[i] = edge_span<-1>(c.v[i], by, nbx, c.left[i], true);
    c.right[i] = edge_span<1>(c.v[i + 1], by, nbx, c.right[i], true);
    c.bottom[i] = edge_span<1>(c.hb[i], by, nbx, c.bottom[i], true);
    c.top[i] = edge_span<-1>(c.ht[i], by, nbx, c.top[i], true);
  }
  c.by = by;
}

/// Cell row j's cache (slot j mod 2, so that rows j and j + 1 are held
/// together), prepared if it holds another row, with the spans of bin row by.
template <typename Table>
inline CellRowCache<Table>& cached_row(const Table& t, const GridBuild<Table>& g, CellRowCache<Table> (&cache)[2],
                                       std::int32_t j, std::int32_t by) {
  CellRowCache<Table>& c = cache[j & 1];
  if (c.j != j) prep_cell_row(t, g, j, c, cache[(j + 1) & 1]);
  if (c.by != by) cell_row_spans(t, by, c);
  return c;
}

/// Writes entry e into bins [s.lo, s.hi] of the row: always (whole-cell
/// entries, which no other cell's can contradict), or only over kGridSlow
/// (splits: a bin inside a cell takes the cell).
template <bool kOverSlowOnly, typename Table>
inline void write_span(Table& t, std::int32_t by, BinSpan s, typename Table::GridEntry e) {
  if (s.hi < s.lo) return;  // empty, as most split spans are
  const std::int32_t cap = static_cast<std::int32_t>(Table::kGridCapX);
  const std::int32_t lo = s.lo > 0 ? s.lo : 0, hi = s.hi < cap ? s.hi : cap - 1;
  typename Table::GridEntry* row = t.grid + by * t.grid_nx;
  for (std::int32_t bx = lo; bx <= hi; ++bx) {
    if (!kOverSlowOnly || row[bx] == Table::kGridSlow) row[bx] = e;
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

/// The bins of the row outside one edge's span s (a prefix [0, hi] or a
/// suffix [lo, n - 1] of the row, possibly empty or full).
inline BinSpan outside_of(BinSpan s, std::int32_t n) {
  return s.lo <= 0 ? make_span(s.hi + 1, n - 1) : make_span(0, s.lo - 1);
}

/// The whole-cell and split bins of cell row j in one bin row: a bin inside
/// cell c's four edges (c and its neighbours enabled) records c; a bin inside
/// the union of c and its right (or upper) neighbour n, crossing only the
/// edge between them (both neighbourhoods enabled, same flag), records the
/// split. `up`: the spans of cell row j + 1, or nullptr when it is not
/// reached by this bin row or does not exist. A split is written only over
/// the bins inside neither cell: those inside c already hold c, those inside
/// n get n when n is filled (later in this loop, or in cell row j + 1 of
/// this bin row), which overwrites whatever a split wrote.
template <typename Table>
inline void fill_cell_row(Table& t, std::int32_t by, std::int32_t j, const CellRowCache<Table>& s,
                          const CellRowCache<Table>* up) {
  const std::int32_t nx = t.info.nx, nbx = t.grid_nx;
  for (std::int32_t i = 0; i + 1 < nx && i + 1 < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
    if (!s.usable[i]) continue;
    const BinSpan lbt = meet(meet(s.left[i], s.bottom[i]), s.top[i]);
    const std::uint32_t flag = s.flag[i];
    write_span<false>(t, by, meet(lbt, s.right[i]),
                      static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(j * (nx - 1) + i) | flag));
    if (i + 2 < nx && s.usable[i + 1] && s.flag[i + 1] == flag) {
      const BinSpan n = meet(meet(s.right[i + 1], s.bottom[i + 1]), s.top[i + 1]);
      const BinSpan between = meet(outside_of(s.right[i], nbx), outside_of(s.left[i + 1], nbx));
      write_span<true>(t, by, meet(meet(lbt, n), between), split_entry(t, i, j, j * nx + i + 1));
    }
    if (up != nullptr && up->usable[i] && up->flag[i] == flag) {
      const BinSpan lrb = meet(meet(s.left[i], s.right[i]), s.bottom[i]);
      const BinSpan n = meet(meet(up->left[i], up->right[i]), up->top[i]);
      const BinSpan between = meet(outside_of(s.top[i], nbx), outside_of(up->bottom[i], nbx));
      write_span<true>(t, by, meet(meet(lrb, n), between),
                       split_entry(t, i, j + 1, static_cast<std::int32_t>(Table::kHEdge0) + (j + 1) * (nx - 1) + i));
    }
  }
}

/// Rim-rule counts of the two x edges of every bin column (first, second)
/// and of the two y edges of every bin row, and the threshold between them
/// (the last column or row mean m with edge0 < m <= edge1; -1: none), so
/// that a rim bin needs neither: computed once per axis instead of once per
/// bin.
template <typename Table>
struct RimCounts {
  std::int16_t x0[Table::kGridCapX], x1[Table::kGridCapX], x_line[Table::kGridCapX];
  std::int16_t y0[Table::kGridCapY], y1[Table::kGridCapY], y_line[Table::kGridCapY];
};

/// The counts of means <= e0 and <= e1 (means[1..last]) and the last k with e0 < means[k] <= e1.
template <typename Table>
inline void rim_count(const typename Table::Px* means, std::int32_t last, std::int32_t cap, typename Table::Px e0,
                      typename Table::Px e1, std::int16_t& n0, std::int16_t& n1, std::int16_t& line) {
  std::int32_t c0 = 0, c1 = 0, l = -1;
  for (std::int32_t k = 1; k + 1 < cap && k <= last; ++k) {
    const bool le0 = means[k] <= e0, le1 = means[k] <= e1;
    c0 += le0 ? 1 : 0;
    c1 += le1 ? 1 : 0;
    l = (!le0 && le1) ? k : l;
  }
  n0 = static_cast<std::int16_t>(c0);
  n1 = static_cast<std::int16_t>(c1);
  line = static_cast<std::int16_t>(l);
}

/// rim_count for every bin of one axis (bins of 2^k px from grid_lo). When
/// the means are in ascending order, as a mesh's column and row means are,
/// the counts are two pointers that only move forward as the bin edges do
/// (the means up to index c are those <= e), and the threshold within a bin
/// is the last mean counted by e1 and not by e0; otherwise each bin counts
/// the means anew (rim_count).
template <typename Table>
inline void rim_axis(const typename Table::Px* means, std::int32_t last, std::int32_t cap, typename Table::Px grid_lo,
                     std::int32_t k, std::int32_t bins, std::int16_t* n0, std::int16_t* n1, std::int16_t* line) {
  const std::int32_t top = last < cap - 2 ? last : cap - 2;  // rim_count reads means[1..top]
  bool ascending = true;
  for (std::int32_t m = 2; m <= top; ++m) ascending = ascending && !(means[m] < means[m - 1]);
  std::int32_t c0 = 0, c1 = 0;
  for (std::int32_t b = 0; b < bins; ++b) {
    const typename Table::Px e0 = grid_coord<Table>(grid_lo, k, b, -1), e1 = grid_coord<Table>(grid_lo, k, b + 1, 1);
    if (!ascending) {
      rim_count<Table>(means, last, cap, e0, e1, n0[b], n1[b], line[b]);
      continue;
    }
    while (c0 < top && means[c0 + 1] <= e0) ++c0;  // bounded by top, over all bins
    while (c1 < top && means[c1 + 1] <= e1) ++c1;
    n0[b] = static_cast<std::int16_t>(c0);
    n1[b] = static_cast<std::int16_t>(c1);
    line[b] = static_cast<std::int16_t>(c1 > c0 ? c1 : -1);
  }
}

template <typename Table>
STARCAL_OUT_OF_LINE void rim_counts(const Table& t, RimCounts<Table>& r) {
  const std::int32_t cx = static_cast<std::int32_t>(Table::kMaxNx), cy = static_cast<std::int32_t>(Table::kMaxNy);
  const std::int32_t bx = t.grid_nx < static_cast<std::int32_t>(Table::kGridCapX) ? t.grid_nx
                                                                                 : static_cast<std::int32_t>(Table::kGridCapX);
  const std::int32_t by = t.grid_ny < static_cast<std::int32_t>(Table::kGridCapY) ? t.grid_ny
                                                                                 : static_cast<std::int32_t>(Table::kGridCapY);
  rim_axis<Table>(t.col_mean_x, t.info.nx - 2, cx, t.grid_lo_x, t.grid_kx, bx, r.x0, r.x1, r.x_line);
  rim_axis<Table>(t.row_mean_y, t.info.ny - 2, cy, t.grid_lo_y, t.grid_ky, by, r.y0, r.y1, r.y_line);
}

/// sigma·side(e) > tol at every corner of [x0, x1] x [y0, y1]: at the least
/// corner, with the tolerance of edge_bins_float (0 in fixed point), in
/// double. Only for a cell row no longer cached (cell_row_clear_of_bin).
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

/// Cell row j cannot contain any point of bin [x0, x1] x [y0, y1]: for every
/// cell whose node bounding box meets the bin, one of its edges has the
/// whole bin strictly outside, and the cell is enabled. From the table's
/// edges, for a cell row that is no longer cached.
template <typename Table>
STARCAL_OUT_OF_LINE bool cell_row_clear_of_rect(const Table& t, const MeshBox<Table>& m, std::int32_t j, typename Table::Px x0,
                                         typename Table::Px x1, typename Table::Px y0, typename Table::Px y1) {
  const std::int32_t nx = t.info.nx;
  const auto& X = t.node_x;
  const auto& Y = t.node_y;
  for (std::int32_t i = 0; i <= nx - 2 && i + 1 < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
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
  return true;
}

/// The bin's rectangle [x0, x1] x [y0, y1], enlarged by 1/64 bin.
template <typename Table>
struct BinRect {
  typename Table::Px x0, x1, y0, y1;
};
template <typename Table>
inline BinRect<Table> bin_rect(const Table& t, std::int32_t bx, std::int32_t by) {
  return BinRect<Table>{grid_coord<Table>(t.grid_lo_x, t.grid_kx, bx, -1),
                        grid_coord<Table>(t.grid_lo_x, t.grid_kx, bx + 1, 1),
                        grid_coord<Table>(t.grid_lo_y, t.grid_ky, by, -1),
                        grid_coord<Table>(t.grid_lo_y, t.grid_ky, by + 1, 1)};
}

/// The same for bin (bx, by) from the cached cell row: the node bounding
/// boxes as bin ranges, the edges in grid units (integer arithmetic).
template <typename Table>
inline bool cell_row_clear_of_bin(const Table& t, const CellRowCache<Table>& c, std::int32_t bx, std::int32_t by) {
  const std::int32_t nx = t.info.nx;
  for (std::int32_t i = 0; i <= nx - 2 && i + 1 < static_cast<std::int32_t>(Table::kMaxNx); ++i) {
    if (bx < c.bx0[i] || bx > c.bx1[i] || by < c.by0[i] || by > c.by1[i]) continue;  // boxes apart
    if ((t.cell_flags[c.j * (nx - 1) + i] & common::kCellDisabled) != 0) return false;
    if (!(bin_clear(c.v[i], 1, bx, by) || bin_clear(c.v[i + 1], -1, bx, by) || bin_clear(c.hb[i], -1, bx, by) ||
          bin_clear(c.ht[i], 1, bx, by))) {
      return false;
    }
  }
  return true;
}

/// True when no cell can contain any point of the bin: every cell whose node
/// bounding box meets the bin is enabled and has the whole bin strictly
/// outside one of its edges. Only the cell rows whose band meets the bin row
/// can hold such a cell.
template <typename Table>
STARCAL_OUT_OF_LINE bool bin_outside_mesh(const Table& t, const GridBuild<Table>& g, const CellRowCache<Table> (&cache)[2],
                                   std::int32_t bx, std::int32_t by) {
  const std::int32_t jmax = t.info.ny - 2;
  for (std::int32_t j = 0; j <= jmax && j + 1 < static_cast<std::int32_t>(Table::kMaxNy); ++j) {
    if (!band_meets(g, j, by)) continue;
    const CellRowCache<Table>& c = cache[j & 1];
    if (c.j == j) {
      if (!cell_row_clear_of_bin(t, c, bx, by)) return false;
    } else {
      const BinRect<Table> r = bin_rect(t, bx, by);
      if (!cell_row_clear_of_rect(t, g.box, j, r.x0, r.x1, r.y0, r.y1)) return false;
    }
  }
  return true;
}

/// The split entry of a rim bin crossed by exactly one rim-rule threshold,
/// `line` (the one between the bin's edges: thresholds need not be sorted);
/// both rim cells must carry the same flags, since a split entry has one set.
template <typename Table>
inline typename Table::GridEntry rim_split_entry(const Table& t, const std::int32_t (&c)[4], std::int32_t line,
                                                 bool col_split) {
  const std::int32_t nx = t.info.nx;
  const std::int32_t rim = c[2] * (nx - 1) + c[0];
  // base: left of a column line (side > 0, step +1), above a row line (step -(nx-1))
  const std::int32_t base = col_split ? rim : c[3] * (nx - 1) + c[0];
  const std::int32_t edge = line < 0 ? -1
                            : col_split ? static_cast<std::int32_t>(Table::kMaxVEdges) + line
                                        : static_cast<std::int32_t>(Table::kRowThreshold0) + line;
  const std::int32_t other = col_split ? rim + 1 : rim;
  if (edge < 0 || (t.cell_flags[base] != 0u) != (t.cell_flags[other] != 0u)) return Table::kGridSlow;
  const std::uint32_t flagged = t.cell_flags[rim] != 0u ? Table::kGridFlagged : 0u;
  return static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(base) | Table::kGridExtrapolated |
                                                flagged | Table::kGridSplit |
                                                (static_cast<std::uint32_t>(edge) << Table::kGridEdgeShift));
}

/// The rim entry of bin (bx, by) if it lies wholly outside the mesh: the
/// rim cell, extrapolated, when every point of the bin gets the same
/// rim-rule index (no column / row mean within the bin), or a split across
/// the one threshold inside it; kGridSlow when more than one threshold
/// crosses the bin (the exact lookup).
template <typename Table>
inline typename Table::GridEntry rim_entry(const Table& t, const RimCounts<Table>& r, std::int32_t bx, std::int32_t by) {
  const std::int32_t c[4] = {r.x0[bx], r.x1[bx], r.y0[by], r.y1[by]};  // ci0, ci1, cj0, cj1
  const bool col_split = c[1] == c[0] + 1 && c[2] == c[3];
  const bool row_split = c[3] == c[2] + 1 && c[0] == c[1];
  if (col_split || row_split) return rim_split_entry(t, c, col_split ? r.x_line[bx] : r.y_line[by], col_split);
  if (c[0] != c[1] || c[2] != c[3]) return Table::kGridSlow;
  const std::int32_t rim = c[2] * (t.info.nx - 1) + c[0];
  const std::uint32_t flagged = t.cell_flags[rim] != 0u ? Table::kGridFlagged : 0u;
  return static_cast<typename Table::GridEntry>(static_cast<std::uint32_t>(rim) | Table::kGridExtrapolated | flagged);
}

/// The bins of row `by` that no cell's whole-cell or split span took get
/// their rim entry when no cell can contain any point of them
/// (bin_outside_mesh; beyond the x hull of the cell rows met, at once).
/// Then locate_cell answers that: a point in no cell's four half-planes
/// never settles, so it is flagged and given the rim-rule cell. (A bin whose
/// centre lies in a cell is never outside the mesh, so it stays kGridSlow.)
template <typename Table>
STARCAL_OUT_OF_LINE void rim_bin_row(Table& t, const GridBuild<Table>& g, const CellRowCache<Table> (&cache)[2],
                              const RimCounts<Table>& r, BinSpan hull, std::int32_t by) {
  const std::int32_t nbx = t.grid_nx < static_cast<std::int32_t>(Table::kGridCapX) ? t.grid_nx
                                                                               : static_cast<std::int32_t>(Table::kGridCapX);
  typename Table::GridEntry* row = t.grid + by * t.grid_nx;
  auto visit = [&](std::int32_t bx) {
    if (row[bx] != Table::kGridSlow) return;
    const typename Table::GridEntry e = rim_entry(t, r, bx, by);
    if (e != Table::kGridSlow && (bx < hull.lo || bx > hull.hi || bin_outside_mesh(t, g, cache, bx, by))) row[bx] = e;
  };
  // A row that meets the inner box: its bins there are not visited at all.
  const bool inner_row = by >= g.inner_y.lo && by <= g.inner_y.hi && g.inner_x.lo <= g.inner_x.hi;
  const std::int32_t skip_lo = inner_row ? g.inner_x.lo : nbx, skip_hi = inner_row ? g.inner_x.hi : nbx - 1;
  for (std::int32_t bx = 0; bx < nbx && bx < skip_lo; ++bx) visit(bx);  // bounded by the grid capacity
  for (std::int32_t bx = skip_hi + 1; bx < nbx; ++bx) visit(bx);
}

/// Load-time code, kept out of line (STARCAL_OUT_OF_LINE) so that inlining it
/// does not use up the compiler's growth budget of a unit that also holds the
/// per-star path (seen on the Cortex-M7: correct_star stopped being inlined).
/// Bin row `by`: the whole-cell and split entries from the cell rows whose
/// band it meets (in ascending order, each from its cache, row j + 1's
/// spans computed once and reused as row j's when the loop gets there),
/// then the rim entries of the bins left over (the row is final by then:
/// no other bin row writes into it).
template <typename Table>
STARCAL_OUT_OF_LINE void fill_bin_row(Table& t, const GridBuild<Table>& g, CellRowCache<Table> (&cache)[2],
                               const RimCounts<Table>& rim, std::int32_t by) {
  BinSpan hull = make_span(t.grid_nx + 1, -2);
  const std::int32_t jmax = t.info.ny - 2;
  for (std::int32_t j = 0; j <= jmax && j + 1 < static_cast<std::int32_t>(Table::kMaxNy); ++j) {
    if (!band_meets(g, j, by)) continue;
    const CellRowCache<Table>& s = cached_row(t, g, cache, j, by);
    hull = BinSpan{s.hull_lo < hull.lo ? static_cast<std::int16_t>(s.hull_lo) : hull.lo,
                   s.hull_hi > hull.hi ? static_cast<std::int16_t>(s.hull_hi) : hull.hi};
    const bool up = j + 1 <= jmax && band_meets(g, j + 1, by);
    const CellRowCache<Table>* u = up ? &cached_row(t, g, cache, j + 1, by) : nullptr;
    fill_cell_row(t, by, j, s, u);
  }
  rim_bin_row(t, g, cache, rim, hull, by);
}

/// The per-load constants: the bin rows each cell row's node band (node
/// rows j and j + 1) can meet, as bin_reach gives them.
template <typename Table>
STARCAL_OUT_OF_LINE void grid_build_setup(const Table& t, GridBuild<Table>& g) {
  g.box = mesh_box(t);
  g.slack = edge_bins_slack(t.grid_nx, t.grid_ny);
  for (std::int32_t j = 0; j + 1 < t.info.ny && j + 1 < static_cast<std::int32_t>(Table::kMaxNy); ++j) {
    const auto lo = t.row_lo_y[j] < t.row_lo_y[j + 1] ? t.row_lo_y[j] : t.row_lo_y[j + 1];
    const auto hi = t.row_hi_y[j] > t.row_hi_y[j + 1] ? t.row_hi_y[j] : t.row_hi_y[j + 1];
    g.band_lo[j] = static_cast<std::int16_t>(bin_reach<Table>(t.grid_lo_y, t.grid_ky, t.grid_inv_wy, t.grid_ny, lo, false));
    g.band_hi[j] = static_cast<std::int16_t>(bin_reach<Table>(t.grid_lo_y, t.grid_ky, t.grid_inv_wy, t.grid_ny, hi, true));
  }
  inner_bins(t, g);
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
  // Every bin starts with the exact lookup; row by row, the spans of the
  // cells and their shared edges claim whole-cell and split bins, then what
  // is left gets the rim entry when it lies wholly outside the mesh.
  constexpr std::int32_t kCap = static_cast<std::int32_t>(Table::kGridCapX * Table::kGridCapY);
  const std::int32_t bins = t.grid_nx * t.grid_ny < kCap ? t.grid_nx * t.grid_ny : kCap;
  for (std::int32_t k = 0; k < bins; ++k) t.grid[k] = Table::kGridSlow;
  // A mesh that needs the exact lookup (TableInfo::exact_lookup): no bin
  // answers, so every runtime's every star takes the one exact computation.
  if (t.info.exact_lookup != 0u) return;
  detail::GridBuild<Table> g;
  detail::grid_build_setup(t, g);
  detail::RimCounts<Table> rim{};
  detail::rim_counts(t, rim);
  detail::CellRowCache<Table> cache[2];
  for (std::int32_t by = 0; by < t.grid_ny; ++by) detail::fill_bin_row(t, g, cache, rim, by);
}

}  // namespace detail

}  // namespace starcal::flight
