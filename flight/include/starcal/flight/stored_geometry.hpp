// The decoder's premises on the table's geometry (table_decoder.hpp,
// derive_geometry), decided once on the STORED numbers in the fixed-point
// runtime's canonical forms (pixel values rounded to Q16, integer
// arithmetic only), for every runtime alike.
//
// Why not on each runtime's own fields: double keeps a stored f64 node
// exactly, float rounds it to 24 bits (coarser than Q16 above 256 px),
// FixedPx to Q16. A cell corner within that rounding of a straight angle is
// then strictly convex for one runtime and folded for another, a node or a
// principal point within it of a range's end is inside for one and outside
// for another, and a cell centre's index guess within it of a whole cell is
// K - 1 cells off for one and K for another: one runtime loaded a table that
// another refused (kOk against kBadMesh, kOutOfRange or kLookupUnbounded),
// or the first refusal of one was a later check's of another (a folded cell
// with an absurd inv_cell: kBadMesh against the plausibility check's
// kOutOfRange). The fixed-point runtime's Q16 nodes are
// exactly the values decided on here, so its range analysis (corrector.hpp)
// keeps its premises; a floating runtime's nodes differ from them by its own
// rounding only, which the floating arithmetic does not amplify.
//
// Checks, in order (the first failure is reported):
//   f >= 1.5·max(W, H), exactly on the stored value (table_plausibility.hpp)  -> kOutOfRange
//   every node in [-W/2, 1.5W] x [-H/2, 1.5H]                               -> kOutOfRange
//   centre and (x0, y0) in the box [-W/4, 1.25W] x [-H/4, 1.25H]           -> kOutOfRange
//   the detector inside |xn|, |yn| <= 1.5 (table_plausibility.hpp)        -> kOutOfRange
//   every enabled cell strictly convex, counter-clockwise A -> B -> D -> C   -> kBadMesh
//   the index guess within kMaxLookupSteps - 1 cells at every cell centre,
//   computed as the fixed-point runtime does (guess_cell)                -> kLookupUnbounded
// and, in the same pass, whether every cell (enabled or not) is
// well-conditioned (well_conditioned_cell): if not, every runtime locates
// stars with the exact lookup (TableInfo::exact_lookup).
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/flight/cell_lookup.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/load_premises.hpp"
#include "starcal/flight/table_plausibility.hpp"

namespace starcal::flight::detail {

namespace stored_geometry {

using plausibility::StoredTable;

/// Whether a·b > c·d, exactly, for |a|, |b|, |c|, |d| < 2^32: each product's
/// magnitude fits 64 unsigned bits (Q16 node differences of a 32768-px
/// detector reach 2^32, whose products would overflow a signed 64-bit side).
inline bool product_greater(std::int64_t a, std::int64_t b, std::int64_t c, std::int64_t d) {
  auto sign = [](std::int64_t v) { return v > 0 ? 1 : (v < 0 ? -1 : 0); };
  auto mag = [](std::int64_t v) { return static_cast<std::uint64_t>(v < 0 ? -v : v); };
  const int sp = sign(a) * sign(b);
  const int sq = sign(c) * sign(d);
  if (sp != sq) return sp > sq;
  if (sp == 0) return false;  // both products zero
  const std::uint64_t p = mag(a) * mag(b);
  const std::uint64_t q = mag(c) * mag(d);
  return sp > 0 ? p > q : p < q;
}

/// Whether p lies strictly left of the directed edge a -> b (Q16, exact).
inline bool strictly_left(const std::int64_t a[2], const std::int64_t b[2], const std::int64_t p[2]) {
  return product_greater(b[0] - a[0], p[1] - a[1], b[1] - a[1], p[0] - a[0]);
}

/// The point stored at scalars (ix, iy) in the box [-W/4, 1.25W] x [-H/4, 1.25H] (Q16).
inline bool in_box(const StoredTable& v, std::size_t ix, std::size_t iy) {
  const std::int64_t W = v.h->detector_width, H = v.h->detector_height;
  constexpr std::int32_t q = TableRepr<FixedPx>::kQPx;
  std::int64_t x = 0, y = 0;
  if (!v.px(ix, x) || !v.px(iy, y)) return false;
  return x >= premise::kBoxLo.in_q(W, q) && x <= premise::kBoxHi.in_q(W, q) && y >= premise::kBoxLo.in_q(H, q) &&
         y <= premise::kBoxHi.in_q(H, q);
}

/// The index guess in the fixed-point runtime's forms (slopes Q30, offsets
/// Q16), shaped as the table guess_cell reads (cell_lookup.hpp), so that the
/// check below computes the guess exactly as the fixed-point runtime does.
struct StoredGuess {
  using Repr = TableRepr<FixedPx>;
  using Px = Repr::Px;
  struct {
    std::int32_t nx = 0;
    std::int32_t ny = 0;
  } info;
  Repr::GuessLin ux = 0, uy = 0, vx = 0, vy = 0;
  Repr::GuessOff u0 = 0, v0 = 0;
};

/// The stored index guess; false if a value is out of its range (refused at
/// conversion already).
inline bool read_guess(const StoredTable& v, StoredGuess& g) {
  namespace sc = common::sc;
  using R = StoredGuess::Repr;
  const std::size_t lin[4] = {sc::kGuessUx, sc::kGuessUy, sc::kGuessVx, sc::kGuessVy};
  std::int32_t* lin_out[4] = {&g.ux, &g.uy, &g.vx, &g.vy};
  for (int k = 0; k < 4; ++k) {
    std::int64_t raw = 0;
    if (!number_to_fixed_raw(v.number(lin[k]), R::kQGuessLin, R::kMaxGuessLin * fx::pow2(R::kQGuessLin), raw)) return false;
    *lin_out[k] = static_cast<std::int32_t>(raw);
  }
  std::int64_t u0 = 0, v0 = 0;
  if (!number_to_fixed_raw(v.number(sc::kGuessU0), R::kQGuessOff, R::kMaxGuessOff * fx::pow2(R::kQGuessOff), u0) ||
      !number_to_fixed_raw(v.number(sc::kGuessV0), R::kQGuessOff, R::kMaxGuessOff * fx::pow2(R::kQGuessOff), v0)) {
    return false;
  }
  g.u0 = static_cast<std::int32_t>(u0);
  g.v0 = static_cast<std::int32_t>(v0);
  g.info.nx = v.h->nx;
  g.info.ny = v.h->ny;
  return true;
}

/// A node in Q16 (|x|, |y| <= kI32Max after conversion).
struct NodeQ16 {
  std::int32_t x = 0;
  std::int32_t y = 0;
};

/// Whether the cell A, B, C, D (A = (i, j), B = (i+1, j), C = (i, j+1),
/// D = (i+1, j+1)) is strictly convex and counter-clockwise A -> B -> D -> C.
inline bool cell_convex(const NodeQ16& a, const NodeQ16& b, const NodeQ16& c, const NodeQ16& d) {
  const std::int64_t p[4][2] = {{a.x, a.y}, {b.x, b.y}, {d.x, d.y}, {c.x, c.y}};  // the ring A, B, D, C
  for (int k = 0; k < 4; ++k) {
    if (!strictly_left(p[k], p[(k + 1) % 4], p[(k + 2) % 4])) return false;
  }
  return true;
}

/// The slack of a well-conditioned cell's corners (well_conditioned_cell):
/// half of it, 1/128 px, is a move of its nodes that cannot make a corner
/// straight. That is well above a floating runtime's rounding of a node
/// (float at 32768 px: 2^-9 px) and of an edge test, so there each
/// runtime's walk decides as one on the exact nodes would, but within that
/// distance of an edge, a rim threshold or a guess boundary.
inline constexpr std::int64_t kNodeSlackQ8 = 4;  // 1/64 px in Q8

/// floor(v / 256): a Q16 value in Q8, by an unsigned shift of the value
/// offset by 2^31 (so without a right shift of a negative number).
inline std::int32_t q8_floor(std::int32_t v) {
  const std::uint32_t u = static_cast<std::uint32_t>(v) ^ 0x80000000u;  // v + 2^31, as unsigned
  return static_cast<std::int32_t>(u >> 8) - (std::int32_t{1} << 23);
}

/// Whether every corner of the cell A, B, C, D (the ring A -> B -> D -> C)
/// turns left by more than a move of its three nodes by half of
/// kNodeSlackQ8 can undo: e1 x e2 > 2·slack·(|e1|_1 + |e2|_1), on the nodes
/// in Q8 (q8_floor: a deterministic function of the stored nodes, the same
/// in every runtime, whose products fit 64 bits for any detector). A move
/// by δ changes the cross product by at most 2δ·(|e1|_1 + |e2|_1) + 8δ²; the
/// Q8 flooring moves each difference by less than 2^-8 px, so half the
/// margin is left for moves (tests/flight/test_exact_lookup.cpp checks
/// moves up to 1/128 px over random cells). It implies strict convexity in
/// Q16: the flooring moves the Q32 cross product by less than
/// 2^8·2^8·(|e1|_1 + |e2|_1) + 2^17, less than its margin of
/// 2^16·(8·(|e1|_1 + |e2|_1) + 1) there for every nonzero pair.
/// A cell that fails it is folded, or nearly so, or has an edge shorter than
/// about 1/32 px: then the line of one of its edges may run through a cell,
/// or its side be its nodes' rounding, and only an exact lookup gives every
/// runtime one answer (TableInfo::exact_lookup).
inline bool well_conditioned_cell(const NodeQ16& a, const NodeQ16& b, const NodeQ16& c, const NodeQ16& d) {
  const NodeQ16* ring[4] = {&a, &b, &d, &c};
  std::int32_t ex[4], ey[4], l1[4];  // edge k: ring[k] -> ring[k + 1], Q8; its 1-norm
  for (int k = 0; k < 4; ++k) {
    const NodeQ16& p = *ring[k];
    const NodeQ16& q = *ring[(k + 1) % 4];
    ex[k] = q8_floor(q.x) - q8_floor(p.x);  // |.| < 2^25
    ey[k] = q8_floor(q.y) - q8_floor(p.y);
    l1[k] = (ex[k] < 0 ? -ex[k] : ex[k]) + (ey[k] < 0 ? -ey[k] : ey[k]);
  }
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) % 4;
    const std::int64_t cross = fx::mul_i32(ex[k], ey[n]) - fx::mul_i32(ey[k], ex[n]);
    if (!(cross > 2 * kNodeSlackQ8 * (static_cast<std::int64_t>(l1[k]) + l1[n]))) return false;
  }
  return true;
}

/// Whether the index guess at the cell's centre (the mean of its corners,
/// Q16) lies within kMaxLookupSteps - 1 cells of cell (i, j).
inline bool guess_within_reach(const StoredGuess& g, std::int32_t i, std::int32_t j, const NodeQ16& a,
                               const NodeQ16& b, const NodeQ16& c, const NodeQ16& d) {
  const std::int64_t sx = static_cast<std::int64_t>(a.x) + b.x + c.x + d.x;
  const std::int64_t sy = static_cast<std::int64_t>(a.y) + b.y + c.y + d.y;
  std::int32_t gi = 0, gj = 0;
  guess_cell(g, static_cast<StoredGuess::Px>(sx / 4), static_cast<StoredGuess::Px>(sy / 4), gi, gj);
  const std::int32_t di = gi > i ? gi - i : i - gi;
  const std::int32_t dj = gj > j ? gj - j : j - gj;
  return di <= common::kMaxLookupSteps - 1 && dj <= common::kMaxLookupSteps - 1;
}

/// The checks on the nodes, in one pass that reads each node once (row by
/// row, the row below kept): every node in [-W/2, 1.5W] x [-H/2, 1.5H]
/// (else kOutOfRange, at once: it ranks first), every enabled cell strictly
/// convex and counter-clockwise A -> B -> D -> C (a disabled cell adds no
/// term and is exempt, as in the ground's packer; else kBadMesh), then the
/// stored index guess readable (else kOutOfRange) and within kMaxLookupSteps
/// - 1 cells at every cell centre (else kLookupUnbounded). The statuses rank
/// in that order whichever cell fails first. `ill_conditioned` tells whether
/// some cell, enabled or disabled, is not well_conditioned_cell.
inline common::TableStatus check_mesh_nodes(const StoredTable& v, bool& ill_conditioned) {
  using common::TableStatus;
  const std::int32_t nx = v.h->nx, ny = v.h->ny;
  if (nx > static_cast<std::int32_t>(common::kMaxMeshDim)) return TableStatus::kOutOfRange;  // parse_table_header's bound
  const std::int64_t W = v.h->detector_width, H = v.h->detector_height;
  constexpr std::int32_t q = TableRepr<FixedPx>::kQPx;
  const std::int64_t lo_x = premise::kNodeLo.in_q(W, q), hi_x = premise::kNodeHi.in_q(W, q);
  const std::int64_t lo_y = premise::kNodeLo.in_q(H, q), hi_y = premise::kNodeHi.in_q(H, q);
  StoredGuess g;
  const bool guess_ok = read_guess(v, g);
  bool folded = false, unbounded = false, ill = false;
  NodeQ16 below[common::kMaxMeshDim];  // row j - 1 (row j from column i on once node (i, j) is read)
  for (std::int32_t j = 0; j < ny; ++j) {  // bounded by kMaxMeshDim²
    NodeQ16 left{}, below_left{};  // node (i - 1, j) and node (i - 1, j - 1)
    for (std::int32_t i = 0; i < nx; ++i) {
      std::int64_t x = 0, y = 0;
      if (!v.node(j * nx + i, x, y) || x < lo_x || x > hi_x || y < lo_y || y > hi_y) return TableStatus::kOutOfRange;
      const NodeQ16 here{static_cast<std::int32_t>(x), static_cast<std::int32_t>(y)};
      const NodeQ16 below_here = below[i];
      if (i > 0 && j > 0) {  // cell (i - 1, j - 1): A, B below, C, D on this row
        const std::int32_t ci = i - 1, cj = j - 1;
        // A well-conditioned cell is strictly convex: the exact test only for the others.
        if (!well_conditioned_cell(below_left, below_here, left, here)) {
          ill = true;
          if (v.enabled(cj * (nx - 1) + ci) && !cell_convex(below_left, below_here, left, here)) folded = true;
        }
        if (guess_ok && !guess_within_reach(g, ci, cj, below_left, below_here, left, here)) unbounded = true;
      }
      below_left = below_here;
      below[i] = here;
      left = here;
    }
  }
  ill_conditioned = ill;
  if (folded) return TableStatus::kBadMesh;
  if (!guess_ok) return TableStatus::kOutOfRange;
  return unbounded ? TableStatus::kLookupUnbounded : TableStatus::kOk;
}

}  // namespace stored_geometry

/// All the checks above, in order; kOk or the first failure. `bytes` is a
/// table whose header `h` parsed kOk, whose CRC matched and whose scalars
/// all converted (decode_fields). With kOk, `ill_conditioned` (when given)
/// tells whether the mesh needs the exact lookup (well_conditioned_cell).
inline common::TableStatus check_stored_geometry(const std::uint8_t* bytes, const common::TableHeader& h,
                                                 bool* ill_conditioned = nullptr) {
  using common::TableStatus;
  namespace sc = common::sc;
  const plausibility::StoredTable v{bytes, &h};
  // kOutOfRange from any of these and from the node range test ranks above
  // the mesh's kBadMesh and kLookupUnbounded (check_mesh_nodes).
  if (plausibility::check_focal_length(v) != TableStatus::kOk ||
      !stored_geometry::in_box(v, sc::kCentreX, sc::kCentreY) || !stored_geometry::in_box(v, sc::kX0, sc::kY0)) {
    return TableStatus::kOutOfRange;
  }
  std::int64_t poly_x = 0, poly_y = 0;  // the bound itself is the plausibility check's
  if (plausibility::polynomial_bound(v, poly_x, poly_y) != TableStatus::kOk) return TableStatus::kOutOfRange;
  bool ill = false;
  const TableStatus st = stored_geometry::check_mesh_nodes(v, ill);
  if (ill_conditioned != nullptr) *ill_conditioned = ill;
  return st;
}

}  // namespace starcal::flight::detail
