// Load-time checks that a packed table describes something a lens can do,
// beyond the per-value ranges of table_decoder.hpp: values can each be in
// range and together still describe a correction of thousands of pixels, a
// cell size unrelated to the mesh, or nodes closer than a runtime can tell
// apart. Such a table would make the runtimes disagree (the fixed-point one
// clamps, the floating ones overflow or go off axis) with every star "ok".
//
// Every check here reads the STORED numbers (exactly, or rounded to the
// canonical fixed-point forms below with integer arithmetic), never the
// runtime's converted fields, so that double, float and FixedPx decide the
// same for every table. No floating point: the fixed-point runtime runs them
// too, on processors without an FPU.
//
// Checks, in order (the first failure is reported):
//   f >= 1.5·max(W, H) and f <= 32767 px, compared exactly (with the box
//   premise on (x0, y0) the half field of view on the diagonal is then at
//   most atan(1.25·√2 / 1.5) ≈ 50°)                                  -> kOutOfRange
//   every edge of an enabled cell at least 1/8 of the mean node spacing
//   (max-norm lengths)                                                 -> kBadMesh
//   inv_cell·spacing in [1/2, 2]: the cell coordinate s = (x - node)·inv_cell
//   measures the mesh in cells                                         -> kOutOfRange
//   |s|, |t| <= kMaxLocal cells wherever a star on the detector can use
//   the cell (its corners, and the rim rule's intervals beyond the mesh)  -> kOutOfRange
//   total correction bound B = max|Δ_poly| + max|Δ_cell| over the detector,
//   each axis: B <= max(W, H)/kCorrectionLensDivisor (1/8)             -> kOutOfRange
//
//   (and B <= min(W, H)/kCorrectionBoxDivisor (1/4); both in load_premises.hpp)
//
// The bound is an upper bound, not a sample: |Δ_poly| <= Σ|r_k|·max|m_k| with
// the monomials' maxima over the detector in normalised coordinates, and the
// bilinear cell term takes its largest magnitude over an (s, t) rectangle at
// one of the rectangle's corners. With B <= min(W, H)/4 the corrected point
// of a star on the detector lies inside the box [-W/4, 1.25W] x [-H/4, 1.25H]
// of the fixed-point range analysis (corrector.hpp), |x' - x0| <= 1.5·max(W,
// H) <= f, and |Δ| <= 2048 px: none of that analysis's clamps (total Δ,
// ±32 cells, ±1.5 normalised, ±1 for (x' - x0)/f) acts on the detector, so
// the three runtimes compute the same function there up to rounding.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/cell_flags.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/load_premises.hpp"
#include "starcal/flight/stored_number.hpp"

namespace starcal::flight {

namespace detail {

// The total correction may be at most max(W, H) / premise::kCorrectionLensDivisor,
// on each axis, over the detector (128 px for a 1024-px detector): the
// bound of the widest simulated lens (the 30° preset, about 45 px) stays
// below half the cap (tests/ground/table/test_table_writer.cpp prints the bound of
// every preset).

namespace plausibility {

/// Cell edges shorter than the mean node spacing / this are refused.
inline constexpr std::int64_t kMinEdgeFraction = 8;

/// A CRC-checked table (header parsed kOk), read in canonical forms: pixel
/// values in Q16, coefficients in Q20, factors as a 30-bit ScaledMul.
struct StoredTable {
  const std::uint8_t* bytes = nullptr;
  const common::TableHeader* h = nullptr;

  StoredNumber number(std::size_t index) const { return body_number(bytes, *h, index); }
  /// Body scalar `index` read with the Q byte q (kFixed only), for callers
  /// that know the scalar's class (body_number finds it from the index).
  StoredNumber number_in(std::size_t index, std::int32_t q) const {
    return read_stored(bytes + h->geometry.scalars_offset + h->geometry.width * index,
                       static_cast<common::ScalarKind>(h->kind), q);
  }
  /// index: a pixel-valued scalar (centre, f, x0, y0, a node coordinate).
  bool px(std::size_t index, std::int64_t& out) const {
    return stored_to_fixed_raw(at(index), kind(), h->q_px, TableRepr<FixedPx>::kQPx, fx::kI32Max, out);
  }
  /// index: a coefficient (rx, ry, a cell's g).
  bool coef(std::size_t index, std::int64_t& out) const {
    return stored_to_fixed_raw(at(index), kind(), h->q_coef, TableRepr<FixedPx>::kQCoef,
                               TableRepr<FixedPx>::kMaxCellCoef * TableRepr<FixedPx>::kOneCoef, out);
  }
  const std::uint8_t* at(std::size_t index) const { return bytes + h->geometry.scalars_offset + h->geometry.width * index; }
  common::ScalarKind kind() const { return static_cast<common::ScalarKind>(h->kind); }
  bool mul(std::size_t index, ScaledMul& out) const { return number_to_scaled(number(index), 30, out); }
  bool node(std::int32_t k, std::int64_t& x, std::int64_t& y) const {
    const std::size_t u = static_cast<std::size_t>(k);
    return px(h->geometry.node_x_index + u, x) && px(h->geometry.node_y_index + u, y);
  }
  bool enabled(std::int32_t cell) const {
    return (bytes[h->geometry.flags_offset + static_cast<std::size_t>(cell)] & common::kCellDisabled) == 0;
  }
  std::int64_t width_q16() const { return static_cast<std::int64_t>(h->detector_width) * TableRepr<FixedPx>::kOnePx; }
  std::int64_t height_q16() const { return static_cast<std::int64_t>(h->detector_height) * TableRepr<FixedPx>::kOnePx; }
};

/// round(v · mul · 2^(16 - q)) for a Q16 value v (|v| < 2^32): the result in
/// Q(q). False if it would not fit 62 bits.
inline bool scale_q16(std::int64_t v, const ScaledMul& mul, std::int32_t q, std::int64_t& out) {
  const std::int64_t p = v * mul.m;  // |v| < 2^32, m < 2^30
  const std::int32_t s = mul.shift + 16 - q;
  if (s > 62) {
    out = 0;
  } else if (s >= 1) {
    out = fx::round_shift(p, s);
  } else {
    const std::uint64_t mag = static_cast<std::uint64_t>(p < 0 ? -p : p);
    if (fx::bit_length(mag) - s > 62) return false;
    out = p * fx::pow2(-s);
  }
  return true;
}

/// Whether the stored value v satisfies 2·v >= twice_lo and v <= hi
/// (integers, 0 < twice_lo, hi < 2^40), compared exactly: no rounding of the
/// stored value into a runtime's form can then move it across a limit.
inline bool stored_within(const StoredNumber& n, std::int64_t twice_lo, std::int64_t hi) {
  if (!n.finite || n.mant <= 0) return false;
  const std::int32_t e = n.exp + 1;  // 2·v = mant·2^e
  if (e >= 0) {
    if (fx::bit_length(static_cast<std::uint64_t>(n.mant)) + e > 62) return false;  // 2·v >= 2^62
    const std::int64_t twice = n.mant * fx::pow2(e);
    return twice >= twice_lo && twice <= 2 * hi;
  }
  if (-e > 62) return false;  // 2·v < 1 <= twice_lo
  // 2·v = mant / 2^d: with q = floor(mant / 2^d) and remainder r,
  // 2·v >= L  <=>  q >= L  and  2·v <= H  <=>  q < H or (q == H and r == 0).
  const std::int32_t d = -e;
  const std::int64_t q = n.mant >> d;
  const std::int64_t r = n.mant & (fx::pow2(d) - 1);
  return q >= twice_lo && (q < 2 * hi || (q == 2 * hi && r == 0));
}

/// f >= 1.5·max(W, H) and f <= 32767 px (premise::kFocalMin, kFocalMaxPx),
/// exactly on the stored value.
inline common::TableStatus check_focal_length(const StoredTable& v) {
  const std::int64_t maxdim = v.h->detector_width > v.h->detector_height ? v.h->detector_width : v.h->detector_height;
  const std::int64_t twice_lo = 2 * maxdim * premise::kFocalMin.numer / premise::kFocalMin.denom;  // exact
  if (!stored_within(v.number(common::sc::kF), twice_lo, premise::kFocalMaxPx)) return common::TableStatus::kOutOfRange;
  return common::TableStatus::kOk;
}

/// Max-norm length of the edge between nodes (ax, ay) and (bx, by) (Q16).
inline std::int64_t edge_length(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by) {
  const std::int64_t dx = bx > ax ? bx - ax : ax - bx;
  const std::int64_t dy = by > ay ? by - ay : ay - by;
  return dx > dy ? dx : dy;
}

/// Whether cell (i, j) exists and is enabled.
inline bool cell_in_use(const StoredTable& v, std::int32_t i, std::int32_t j) {
  return i >= 0 && j >= 0 && i + 1 < v.h->nx && j + 1 < v.h->ny && v.enabled(j * (v.h->nx - 1) + i);
}

/// The mesh's edge lengths in one pass (each node read once, row by row,
/// the row below kept): their mean (max-norm, Q16; 0 if a node cannot be
/// read) and the shortest edge of an enabled cell (-1: no enabled cell).
struct EdgeLengths {
  std::int64_t spacing = 0;
  std::int64_t shortest_enabled = -1;
};

inline EdgeLengths mesh_edge_lengths(const StoredTable& v) {
  const std::int32_t nx = v.h->nx, ny = v.h->ny;
  if (nx > static_cast<std::int32_t>(common::kMaxMeshDim)) return EdgeLengths{};  // parse_table_header's bound
  std::int32_t below_x[common::kMaxMeshDim], below_y[common::kMaxMeshDim];  // row j - 1, Q16 (|px| <= kI32Max)
  std::int64_t sum = 0;
  std::int64_t count = 0;
  EdgeLengths out;
  auto take_enabled = [&out](std::int64_t len) {
    out.shortest_enabled = (out.shortest_enabled < 0 || len < out.shortest_enabled) ? len : out.shortest_enabled;
  };
  for (std::int32_t j = 0; j < ny; ++j) {  // bounded by kMaxMeshDim²
    std::int64_t left_x = 0, left_y = 0;
    for (std::int32_t i = 0; i < nx; ++i) {
      std::int64_t x = 0, y = 0;
      if (!v.node(j * nx + i, x, y)) return EdgeLengths{};
      // (i-1, j)-(i, j): bottom of cell (i-1, j), top of (i-1, j-1);
      // (i, j-1)-(i, j): left of cell (i, j-1), right of (i-1, j-1).
      if (i > 0) {
        const std::int64_t lh = edge_length(left_x, left_y, x, y);
        sum += lh;
        ++count;
        if (cell_in_use(v, i - 1, j) || cell_in_use(v, i - 1, j - 1)) take_enabled(lh);
      }
      if (j > 0) {
        const std::int64_t lv = edge_length(below_x[i], below_y[i], x, y);
        sum += lv;
        ++count;
        if (cell_in_use(v, i, j - 1) || cell_in_use(v, i - 1, j - 1)) take_enabled(lv);
      }
      left_x = x;
      left_y = y;
      below_x[i] = static_cast<std::int32_t>(x);
      below_y[i] = static_cast<std::int32_t>(y);
    }
  }
  out.spacing = count > 0 ? sum / count : 0;
  return out;
}

/// Every edge of an enabled cell at least spacing / kMinEdgeFraction long.
inline common::TableStatus check_node_separation(const EdgeLengths& e) {
  const std::int64_t min_len = e.spacing / kMinEdgeFraction;
  if (!(min_len > 0)) return common::TableStatus::kBadMesh;
  return (e.shortest_enabled >= 0 && e.shortest_enabled < min_len) ? common::TableStatus::kBadMesh
                                                                   : common::TableStatus::kOk;
}

/// inv_cell·spacing in [1/2, 2] (max-norm spacing: within √2 of the ground's
/// mean Euclidean spacing, whose inverse the fitter stores).
inline common::TableStatus check_cell_scale(const StoredTable& v, std::int64_t spacing) {
  ScaledMul inv_cell{};
  std::int64_t cells_q20 = 0;  // spacing measured in cells, Q20
  if (!v.mul(common::sc::kInvCell, inv_cell) || !scale_q16(spacing, inv_cell, 20, cells_q20)) {
    return common::TableStatus::kOutOfRange;
  }
  if (cells_q20 < fx::pow2(19) || cells_q20 > fx::pow2(21)) return common::TableStatus::kOutOfRange;
  return common::TableStatus::kOk;
}

/// Extent [lo, hi] (Q16) of one axis of a rectangle.
struct Span {
  std::int64_t lo = 0;
  std::int64_t hi = 0;
  void take(std::int64_t p) {
    lo = p < lo ? p : lo;
    hi = p > hi ? p : hi;
  }
};

/// Mean of the nodes' x (x: true) or y from node `first` on, `count` nodes
/// `stride` apart (a column: stride nx; a row: stride 1), Q16.
inline bool line_mean(const StoredTable& v, std::int32_t first, std::int32_t stride, std::int32_t count, bool x,
                      std::int64_t& out) {
  const std::size_t base = x ? v.h->geometry.node_x_index : v.h->geometry.node_y_index;
  std::int64_t sum = 0;
  for (std::int32_t k = 0; k < count; ++k) {  // bounded by kMaxMeshDim
    std::int64_t c = 0;
    if (!v.px(base + static_cast<std::size_t>(first + k * stride), c)) return false;
    sum += c;
  }
  out = sum / count;
  return true;
}

/// The last two column means and the last two row means cell_region read
/// (slot = index parity: a cell reads columns i and i + 1, rows j and j + 1),
/// so that the rim cells, visited row by row, read each line once or twice
/// instead of four times per cell.
struct LineMeanMemo {
  std::int32_t key[2][2] = {{-1, -1}, {-1, -1}};  // [column / row][parity]
  std::int64_t mean[2][2] = {{0, 0}, {0, 0}};
};

/// A cell's four nodes (Q16): A = (i, j), B = (i+1, j), C = (i, j+1),
/// D = (i+1, j+1), in that order; ok: all four were readable.
struct CellCorners {
  std::int64_t x[4] = {0, 0, 0, 0};
  std::int64_t y[4] = {0, 0, 0, 0};
  bool ok = false;
};

/// Where a star on the detector can use cell (i, j): its corners and, for
/// a cell on the rim of the mesh (the only ones the rim rule gives a star
/// outside the mesh), the rim rule's interval beyond them: column means i and
/// i+1 (the detector edge for the first and last column), rows likewise.
/// Clipped to the detector. False if the cell lies wholly off the detector.
inline bool cell_region(const StoredTable& v, std::int32_t i, std::int32_t j, const CellCorners& q, Span& sx,
                        Span& sy, LineMeanMemo& memo) {
  const std::int32_t nx = v.h->nx, ny = v.h->ny;
  constexpr std::int64_t det_lo = TableRepr<FixedPx>::kDetLoQ16;
  const std::int64_t det_w = v.width_q16() + det_lo, det_h = v.height_q16() + det_lo;
  sx = Span{q.x[0], q.x[0]};
  sy = Span{q.y[0], q.y[0]};
  for (std::int32_t k = 1; k < 4; ++k) {
    sx.take(q.x[k]);
    sy.take(q.y[k]);
  }
  if (i == 0 || j == 0 || i + 2 == nx || j + 2 == ny) {
    auto mean_of = [&](int axis, std::int32_t n) {
      const int slot = static_cast<int>(n & 1);
      if (memo.key[axis][slot] != n) {
        std::int64_t m = 0;
        (void)(axis == 0 ? line_mean(v, n, nx, ny, true, m) : line_mean(v, n * nx, 1, nx, false, m));
        memo.key[axis][slot] = n;
        memo.mean[axis][slot] = m;
      }
      return memo.mean[axis][slot];
    };
    auto column = [&](std::int32_t c) { return mean_of(0, c); };
    auto row = [&](std::int32_t r) { return mean_of(1, r); };
    sx.take(i == 0 ? det_lo : column(i));
    sx.take(i + 2 == nx ? det_w : column(i + 1));
    sy.take(j == 0 ? det_lo : row(j));
    sy.take(j + 2 == ny ? det_h : row(j + 1));
  }
  sx.lo = sx.lo < det_lo ? det_lo : sx.lo;
  sx.hi = sx.hi > det_w ? det_w : sx.hi;
  sy.lo = sy.lo < det_lo ? det_lo : sy.lo;
  sy.hi = sy.hi > det_h ? det_h : sy.hi;
  return sx.lo <= sx.hi && sy.lo <= sy.hi;
}

/// Largest |g0 + g1·s + g2·t + g3·s·t| over the (s, t) rectangle (Q20; |s|,
/// |t| <= kMaxLocal cells, checked by the caller): at one of its corners.
/// st[a][b] = round(s[a]·t[b] / 2^20), shared by the two axes.
inline std::int64_t bilinear_bound(const std::int64_t g[4], const std::int64_t s[2], const std::int64_t t[2],
                                   const std::int64_t st[2][2]) {
  std::int64_t worst = 0;
  for (int a = 0; a < 2; ++a) {
    const std::int64_t gs = g[1] * s[a];
    for (int b = 0; b < 2; ++b) {
      std::int64_t d = g[0] + fx::round_shift(gs + g[2] * t[b] + g[3] * st[a][b], 20);
      d = d < 0 ? -d : d;
      worst = d > worst ? d : worst;
    }
  }
  return worst;
}

/// Largest |Δx_cell|, |Δy_cell| (Q20) of cell c = (i, j) over cell_region;
/// inv_cell: the stored inv_cell, nullptr if it cannot be read (refused at
/// the first enabled cell).
inline common::TableStatus cell_term_bound(const StoredTable& v, const ScaledMul* inv_cell, std::int32_t i,
                                           std::int32_t j, const CellCorners& q, std::int64_t& bx, std::int64_t& by,
                                           LineMeanMemo& memo) {
  bx = by = 0;
  const std::int32_t c = j * (v.h->nx - 1) + i;
  if (!v.enabled(c)) return common::TableStatus::kOk;  // no bilinear term
  // Every node is readable here (mesh_edge_lengths refused the table otherwise).
  if (inv_cell == nullptr || !q.ok) return common::TableStatus::kOutOfRange;
  Span sx, sy;
  if (!cell_region(v, i, j, q, sx, sy, memo)) return common::TableStatus::kOk;  // off the detector
  const std::int64_t ax = q.x[0], ay = q.y[0];
  std::int64_t s[2], t[2];
  if (!scale_q16(sx.lo - ax, *inv_cell, 20, s[0]) || !scale_q16(sx.hi - ax, *inv_cell, 20, s[1]) ||
      !scale_q16(sy.lo - ay, *inv_cell, 20, t[0]) || !scale_q16(sy.hi - ay, *inv_cell, 20, t[1])) {
    return common::TableStatus::kOutOfRange;
  }
  constexpr std::int64_t kLocal = TableRepr<FixedPx>::kMaxLocal * TableRepr<FixedPx>::kOneCoef;
  for (int k = 0; k < 2; ++k) {
    if (s[k] > kLocal || s[k] < -kLocal || t[k] > kLocal || t[k] < -kLocal) return common::TableStatus::kOutOfRange;
  }
  std::int64_t gx[4], gy[4];
  const std::size_t base = v.h->geometry.cell_index + common::sc::kPerCellScalars * static_cast<std::size_t>(c);
  for (std::size_t m = 0; m < 4u; ++m) {
    if (!v.coef(base + m, gx[m]) || !v.coef(base + 4u + m, gy[m])) return common::TableStatus::kOutOfRange;
  }
  const std::int64_t st[2][2] = {{fx::round_shift(s[0] * t[0], 20), fx::round_shift(s[0] * t[1], 20)},
                                  {fx::round_shift(s[1] * t[0], 20), fx::round_shift(s[1] * t[1], 20)}};
  bx = bilinear_bound(gx, s, t, st);
  by = bilinear_bound(gy, s, t, st);
  return common::TableStatus::kOk;
}

/// The largest cell term over the mesh (Q20), each axis: the cells visited
/// row by row, each node read once per row of cells (a cell's right-hand
/// nodes are the next cell's left-hand ones).
inline common::TableStatus largest_cell_term(const StoredTable& v, std::int64_t& cell_x, std::int64_t& cell_y) {
  const std::int32_t nx = v.h->nx;
  ScaledMul inv_cell{};
  const ScaledMul* inv = v.mul(common::sc::kInvCell, inv_cell) ? &inv_cell : nullptr;
  LineMeanMemo memo;
  cell_x = cell_y = 0;
  for (std::int32_t j = 0; j + 1 < v.h->ny; ++j) {  // bounded by the format's mesh limit
    CellCorners q;
    bool left_ok = v.node(j * nx, q.x[0], q.y[0]) && v.node((j + 1) * nx, q.x[2], q.y[2]);
    for (std::int32_t i = 0; i + 1 < nx; ++i) {
      const bool right_ok = v.node(j * nx + i + 1, q.x[1], q.y[1]) && v.node((j + 1) * nx + i + 1, q.x[3], q.y[3]);
      q.ok = left_ok && right_ok;
      std::int64_t cbx = 0, cby = 0;
      const common::TableStatus st = cell_term_bound(v, inv, i, j, q, cbx, cby, memo);
      if (st != common::TableStatus::kOk) return st;
      cell_x = cbx > cell_x ? cbx : cell_x;
      cell_y = cby > cell_y ? cby : cell_y;
      q.x[0] = q.x[1];
      q.y[0] = q.y[1];
      q.x[2] = q.x[3];
      q.y[2] = q.y[3];
      left_ok = right_ok;
    }
  }
  return common::TableStatus::kOk;
}

/// Σ|r_k|·max|m_k| over the detector (Q20), each axis. abs_r, when given,
/// holds |rx[0..8]|, |ry[0..8]| (Q20) to use instead of the stored ones (the
/// largest magnitudes over a temperature range, thermal_decoder.hpp).
inline common::TableStatus polynomial_bound(const StoredTable& v, std::int64_t& bx, std::int64_t& by,
                                            const std::int64_t* abs_r = nullptr) {
  ScaledMul inv_scale{};
  std::int64_t cx = 0, cy = 0;
  if (!v.mul(common::sc::kInvScale, inv_scale) || !v.px(common::sc::kCentreX, cx) || !v.px(common::sc::kCentreY, cy)) {
    return common::TableStatus::kOutOfRange;
  }
  constexpr std::int64_t lo = TableRepr<FixedPx>::kDetLoQ16;
  const std::int64_t ex[2] = {lo - cx, v.width_q16() + lo - cx};
  const std::int64_t ey[2] = {lo - cy, v.height_q16() + lo - cy};
  std::int64_t n[4] = {0, 0, 0, 0};  // xn at both edges, yn at both edges, Q29
  for (int k = 0; k < 2; ++k) {
    if (!scale_q16(ex[k], inv_scale, 29, n[k]) || !scale_q16(ey[k], inv_scale, 29, n[2 + k])) {
      return common::TableStatus::kOutOfRange;
    }
  }
  auto absv = [](std::int64_t a) { return a < 0 ? -a : a; };
  const std::int64_t X = absv(n[0]) > absv(n[1]) ? absv(n[0]) : absv(n[1]);
  const std::int64_t Y = absv(n[2]) > absv(n[3]) ? absv(n[2]) : absv(n[3]);
  constexpr std::int64_t kLim = TableRepr<FixedPx>::kMaxNormQ29;  // the decoder's premise on the detector
  if (X > kLim || Y > kLim) return common::TableStatus::kOutOfRange;
  const std::int64_t X2 = fx::round_shift(X * X, 29), Y2 = fx::round_shift(Y * Y, 29), XY = fx::round_shift(X * Y, 29);
  const std::int64_t m[9] = {X, Y, X2, XY, Y2, fx::round_shift(X2 * X, 29), fx::round_shift(X2 * Y, 29),
                             fx::round_shift(X * Y2, 29), fx::round_shift(Y2 * Y, 29)};
  std::int64_t accx = 0, accy = 0;
  for (std::size_t k = 0; k < 9u; ++k) {
    std::int64_t rx = 0, ry = 0;  // |r| <= 256 px (Q20 < 2^29), m < 2^31: each product < 2^60
    if (!v.coef(common::sc::kRx + k, rx) || !v.coef(common::sc::kRy + k, ry)) return common::TableStatus::kOutOfRange;
    if (abs_r != nullptr) {
      rx = abs_r[k];
      ry = abs_r[9u + k];
    }
    accx += fx::round_shift(absv(rx) * m[k], 29);
    accy += fx::round_shift(absv(ry) * m[k], 29);
  }
  bx = accx;
  by = accy;
  return common::TableStatus::kOk;
}

/// The total correction bound on each axis (Q20): polynomial + the largest cell term.
inline common::TableStatus correction_bound(const StoredTable& v, std::int64_t& bx, std::int64_t& by,
                                            const std::int64_t* abs_r = nullptr) {
  common::TableStatus st = polynomial_bound(v, bx, by, abs_r);
  if (st != common::TableStatus::kOk) return st;
  std::int64_t cell_x = 0, cell_y = 0;
  st = largest_cell_term(v, cell_x, cell_y);
  if (st != common::TableStatus::kOk) return st;
  bx += cell_x;
  by += cell_y;
  return common::TableStatus::kOk;
}

/// B <= min(max(W, H) / kCorrectionLensDivisor, min(W, H) / kCorrectionBoxDivisor) on each axis
/// (abs_r: as for polynomial_bound).
inline common::TableStatus check_correction_bound(const StoredTable& v, const std::int64_t* abs_r = nullptr) {
  std::int64_t bx = 0, by = 0;
  const common::TableStatus st = correction_bound(v, bx, by, abs_r);
  if (st != common::TableStatus::kOk) return st;
  const std::int64_t maxdim = v.h->detector_width > v.h->detector_height ? v.h->detector_width : v.h->detector_height;
  const std::int64_t mindim = v.h->detector_width < v.h->detector_height ? v.h->detector_width : v.h->detector_height;
  const std::int64_t lens_cap = maxdim * TableRepr<FixedPx>::kOneCoef / premise::kCorrectionLensDivisor;
  const std::int64_t box_cap = mindim * TableRepr<FixedPx>::kOneCoef / premise::kCorrectionBoxDivisor;
  const std::int64_t cap = lens_cap < box_cap ? lens_cap : box_cap;
  return (bx <= cap && by <= cap) ? common::TableStatus::kOk : common::TableStatus::kOutOfRange;
}

}  // namespace plausibility

/// All the checks above, in order; kOk or the first failure. `bytes` is a
/// table whose header `h` parsed kOk and whose CRC matched.
inline common::TableStatus check_table_plausible(const std::uint8_t* bytes, const common::TableHeader& h) {
  using common::TableStatus;
  const plausibility::StoredTable v{bytes, &h};
  TableStatus st = plausibility::check_focal_length(v);
  if (st != TableStatus::kOk) return st;
  const plausibility::EdgeLengths edges = plausibility::mesh_edge_lengths(v);
  st = plausibility::check_node_separation(edges);
  if (st != TableStatus::kOk) return st;
  st = plausibility::check_cell_scale(v, edges.spacing);
  if (st != TableStatus::kOk) return st;
  return plausibility::check_correction_bound(v);
}

}  // namespace detail

}  // namespace starcal::flight
