// The frame batch: a frame of centroids corrected into a StarFrame (SoA), with
// answers bit-identical to correct_star() star by star.
//
// Why a second batch: correct_batch() is a loop over correct_star(), whose
// per-star branches (grid bin, split edge, exact lookup, off-detector clamp)
// keep a compiler from vectorising it. Here the common case is one
// branch-free loop over the frame:
//   pass 1, every star: the S-curve step when the table has one (a second
//          instantiation of the loop, so that a table without one runs the
//          loop as before), grid bin -> entry -> cell (split edges resolved by
//          their side test, split_cell()), then eq. 7, 8, 10 through the same
//          detail::correct_in_cell() as correct_star(); stars whose cell the
//          grid cannot give (slow bins, ties on a split edge, off-detector or
//          non-finite centroids) are marked;
//   pass 2, the marked stars only: correct_star(), the exact path.
// With vector gathers (AVX2, AVX-512, SVE) g++ and clang vectorise pass 1 at
// -O3 (or -O2 -ftree-vectorize) with -fno-math-errno (so that sqrt is one
// instruction); without them it is a plain loop of the same cost as
// correct_batch(). Fixed point takes the scalar loop: 64-bit products do not
// vectorise usefully.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "starcal/flight/cell_lookup.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/config.hpp"
#include "starcal/flight/corrector.hpp"
#include "starcal/flight/scurve_corrector.hpp"
#include "starcal/flight/star_frame.hpp"

namespace starcal::flight {

namespace detail {

/// Pass-1 marker in StarFrame::status: the star needs the exact path. Never a
/// final status (pass 2 overwrites every marked star).
inline constexpr std::uint16_t kFrameRedo = 0x8000u;

template <typename Frame, typename Star>
inline void store_star(Frame& out, std::size_t k, const Star& r) {
  out.x_px[k] = r.x_px;
  out.y_px[k] = r.y_px;
  out.vx[k] = r.v.x;
  out.vy[k] = r.v.y;
  out.vz[k] = r.v.z;
  out.status[k] = r.status;
}

// The loop's vectorisation hint (STARCAL_INDEPENDENT_LOOP) is a request:
// where clang's loop vectoriser does not run (-O1, the fuzz build) clang
// reports it as a failed transformation (-Wpass-failed), an error under
// -Werror. The code generated is the same with or without the report.
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wpass-failed"
#endif

/// Pass 1 of correct_frame() (floating point). Its own function so that the
/// restrict-qualified parameters tell the compiler that the outputs alias
/// neither the inputs nor the table (else it cannot vectorise the loop).
template <bool kScurve, typename T, std::size_t NX, std::size_t NY, typename Optics>
inline void frame_pass(const CoefficientTable<T, NX, NY>* STARCAL_RESTRICT tp, const Optics* STARCAL_RESTRICT op,
                       const T* STARCAL_RESTRICT x,
                       const T* STARCAL_RESTRICT y, std::size_t n, T* STARCAL_RESTRICT ox, T* STARCAL_RESTRICT oy,
                       T* STARCAL_RESTRICT ovx, T* STARCAL_RESTRICT ovy, T* STARCAL_RESTRICT ovz,
                       std::uint16_t* STARCAL_RESTRICT ost) {
  using Table = CoefficientTable<T, NX, NY>;
  const Table& t = *tp;
  const Optics& o = *op;
  const T lo_x = t.det_lo_x, hi_x = t.det_hi_x, lo_y = t.det_lo_y, hi_y = t.det_hi_y;
  const T glo_x = t.grid_lo_x, glo_y = t.grid_lo_y;
  const T bin_max_x = static_cast<T>(t.grid_nx - 1), bin_max_y = static_cast<T>(t.grid_ny - 1);
  const std::int32_t grid_nx = t.grid_nx;
  STARCAL_INDEPENDENT_LOOP
  for (std::size_t k = 0; k < n; ++k) {
    // false for NaN; & rather than && keeps it one vector mask
    const bool on = (x[k] >= lo_x) & (x[k] < hi_x) & (y[k] >= lo_y) & (y[k] < hi_y);
    T xk = x[k];
    T yk = y[k];
    if constexpr (kScurve) {
      // As correct_star: the S-curve first, for on-detector stars (the
      // others are redone in pass 2; they are evaluated at (0, 0) here so
      // that no lane indexes the tables with a NaN).
      xk = on ? xk : T(0);
      yk = on ? yk : T(0);
      scurve_correct(t.scurve, xk, yk);
    }
    // Bin of the star, clamped into the grid (NaN -> 0): every lane reads a
    // valid entry; off-detector lanes are redone in pass 2.
    T bx = (xk - glo_x) * t.grid_inv_wx;
    T by = (yk - glo_y) * t.grid_inv_wy;
    bx = bx > T(0) ? bx : T(0);
    by = by > T(0) ? by : T(0);
    bx = bx < bin_max_x ? bx : bin_max_x;
    by = by < bin_max_y ? by : bin_max_y;
    // Loaded unconditionally (a masked gather is slower or unsupported), then
    // replaced for off-detector lanes.
    const std::uint32_t entry = t.grid[static_cast<std::int32_t>(by) * grid_nx + static_cast<std::int32_t>(bx)];
    const std::uint32_t e = on ? entry : Table::kGridSlow;
    const std::uint32_t split = split_cell<true>(t, e, xk, yk);
    // A bitwise select: with ?: the compiler sinks split_cell() into a branch
    // and its gathers become masked loads, which it does not vectorise.
    static_assert(Table::kGridSplit == (1u << 16), "split bit");
    const std::uint32_t use_split = 0u - ((e >> 16) & 1u);  // kGridSplit -> all ones
    const std::uint32_t ci = (split & use_split) | (e & Table::kGridCellMask & ~use_split);
    const bool redo = ci == Table::kGridSlow;
    // Masked so that the compiler knows the index range and gathers with
    // 32-bit indices (else it widens the index arithmetic to 64 bits).
    const std::uint32_t cell = (redo ? 0u : ci) & Table::kGridCellMask;
    const CorrectedStar<T, T> r = detail::correct_in_cell<true>(
        t, o, xk, yk, cell, static_cast<common::StarStatus>((e >> Table::kGridStatusShift) & 3u));
    ox[k] = r.x_px;
    oy[k] = r.y_px;
    ovx[k] = r.v.x;
    ovy[k] = r.v.y;
    ovz[k] = r.v.z;
    ost[k] = redo ? kFrameRedo : r.status;
  }
}

#if defined(__clang__)
#pragma clang diagnostic pop
#endif

}  // namespace detail

namespace detail {

/// The frame batch with optics o (the table itself, or a FrameOptics) and
/// the status bits every star gets.
template <typename Scalar, std::size_t NX, std::size_t NY, std::size_t Capacity, typename Optics>
inline std::size_t correct_frame_with(const CoefficientTable<Scalar, NX, NY>& t, const Optics& o, common::StarStatus extra,
                                      const Scalar* x, const Scalar* y, std::size_t n, StarFrame<Scalar, Capacity>& out) {
  if constexpr (TableRepr<Scalar>::kFixed) {
    for (std::size_t k = 0; k < n; ++k) store_star(out, k, correct_star_with(t, o, x[k], y[k]));
  } else {
    if (t.scurve.bins != 0) {
      frame_pass<true>(&t, &o, x, y, n, out.x_px, out.y_px, out.vx, out.vy, out.vz, out.status);
    } else {
      frame_pass<false>(&t, &o, x, y, n, out.x_px, out.y_px, out.vx, out.vy, out.vz, out.status);
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (out.status[k] == kFrameRedo) store_star(out, k, correct_star_with(t, o, x[k], y[k]));
    }
  }
  if (extra != 0u) {
    for (std::size_t k = 0; k < n; ++k) out.status[k] = static_cast<std::uint16_t>(out.status[k] | extra);
  }
  return n;
}

}  // namespace detail

/// Corrects min(count, Capacity) centroids x[k], y[k] into out (out.count is
/// set); returns how many were processed (the caller loops for more). x and y
/// must not point into out (pass 2 reads the inputs after pass 1 wrote out).
template <typename Scalar, std::size_t NX, std::size_t NY, std::size_t Capacity>
inline std::size_t correct_frame(const CoefficientTable<Scalar, NX, NY>& t, const Scalar* x, const Scalar* y, std::size_t count,
                                 StarFrame<Scalar, Capacity>& out) {
  out.count = 0u;
  if (x == nullptr || y == nullptr) return 0u;
  const std::size_t n = count < Capacity ? count : Capacity;
  detail::correct_frame_with(t, t, detail::without_optics_status(t), x, y, n, out);
  out.count = n;
  return n;
}

/// The same with the optics of a frame (frame_optics.hpp): each star as
/// correct_star(t, o, x, y) gives it. A frame made from another table gives
/// every star the zero vector and kStarNoTable.
template <typename Scalar, std::size_t NX, std::size_t NY, std::size_t Capacity>
inline std::size_t correct_frame(const CoefficientTable<Scalar, NX, NY>& t, const FrameOptics<Scalar>& o,
                                 const Scalar* x, const Scalar* y, std::size_t count, StarFrame<Scalar, Capacity>& out) {
  out.count = 0u;
  if (x == nullptr || y == nullptr) return 0u;
  const std::size_t n = count < Capacity ? count : Capacity;
  if (detail::optics_match(t, o)) {
    detail::correct_frame_with(t, o, o.status, x, y, n, out);
  } else {
    using Vec = typename TableRepr<Scalar>::Vec;
    for (std::size_t k = 0; k < n; ++k) detail::store_star(out, k, detail::optics_mismatch_star<Scalar, Vec>(x[k], y[k]));
  }
  out.count = n;
  return n;
}

}  // namespace starcal::flight
