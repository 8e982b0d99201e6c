// How far the fixed-point runtime's star vector can be from double's on the
// same Q16 centroid and the same table, as a property of the table: for the
// ground (`starcal inspect`) and the tests; the runtime never calls it.
//
// The fixed-point corrector (corrector.hpp) rounds the cell coordinates s, t
// and s·t to Q20 (2^-21 cells at most each), the cell coefficients g0..g3 to
// Q20 (2^-21 px each) and the cell term once more when it sums it. Each
// rounding is multiplied by what multiplies it in eq. 8's local form,
// g0 + g1·s + g2·t + g3·s·t: an error δs in s by ∂/∂s = g1 + g3·t, δt by
// g2 + g3·s, the product's rounding by g3, and a coefficient's by 1, |s|,
// |t|, |s·t|. Over the region where a star on the detector can use the cell
// (the plausibility check's cell_region: its corners and, on the rim, the
// rim rule's intervals out to the detector edge) these are largest at the
// region's (s, t) corners, being linear in each. So, per cell and axis,
//   K = D_s·εs + D_t·εt + |g3|·(2^-21 + εs·εt) + 2^-21·(2 + S + T + S·T)
// with D_s = max|g1 + g3·t|, D_t = max|g2 + g3·s|, S = max|s|, T = max|t|
// over the region, and εs = 2^-21 + S·2^-31 + 2^-17·inv_cell (the Q20
// rounding, inv_cell's 31-bit factor, the node's Q16 rounding), εt alike.
// The cell term's error is at most √(Kx² + Ky²) px in the image plane, at
// most that over f rad in the star vector (eq. 10: (a, b) -> L is
// 1-Lipschitz in angle). On a table with tens of pixels of cell term over a
// few hundred pixels this part alone reaches 0.01″ at f ≈ 3000 px.
//
// The rest of the fixed-point arithmetic does not grow with the table: the
// polynomial's coefficients and monomials (Q20, Q29), x0 - x' (Q18), a and b
// (Q30), the unit vector (Q30) and the S-curve (Q16 centroid) stay within
// kFixedArithmeticArcsec on every test table and fuzzed table; that part is
// measured, this one derived (docs/table-format.md, "The float bound, with
// an S-curve", (a)).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "starcal/common/status.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/flight/table_plausibility.hpp"

namespace starcal::flight {

/// The part of bound (a) for fixed point that does not grow with the table (arcsec).
inline constexpr double kFixedArithmeticArcsec = 0.005;

namespace detail {

/// K for one axis of one cell (px): g in Q20, s and t the region's extents in cells.
inline double cell_rounding_px(const std::int64_t g[4], const double s[2], const double t[2], double eps_s,
                               double eps_t) {
  const double q = std::ldexp(1.0, -20), h = std::ldexp(1.0, -21);
  const double g1 = static_cast<double>(g[1]) * q, g2 = static_cast<double>(g[2]) * q;
  const double g3 = static_cast<double>(g[3]) * q;
  const double d_s = std::fmax(std::fabs(g1 + g3 * t[0]), std::fabs(g1 + g3 * t[1]));
  const double d_t = std::fmax(std::fabs(g2 + g3 * s[0]), std::fabs(g2 + g3 * s[1]));
  const double S = std::fmax(std::fabs(s[0]), std::fabs(s[1])), T = std::fmax(std::fabs(t[0]), std::fabs(t[1]));
  return d_s * eps_s + d_t * eps_t + std::fabs(g3) * (h + eps_s * eps_t) + h * (2.0 + S + T + S * T);
}

/// √(Kx² + Ky²) of enabled cell (i, j), 0 for a disabled cell or one off
/// the detector; false if a number cannot be read (no table that loads).
inline bool cell_rounding_bound(const plausibility::StoredTable& v, const ScaledMul& inv_cell, std::int32_t i,
                                std::int32_t j, plausibility::LineMeanMemo& memo, double& out) {
  out = 0.0;
  const std::int32_t nx = v.h->nx;
  const std::int32_t c = j * (nx - 1) + i;
  if (!v.enabled(c)) return true;
  plausibility::CellCorners q;
  q.ok = v.node(j * nx + i, q.x[0], q.y[0]) && v.node(j * nx + i + 1, q.x[1], q.y[1]) &&
         v.node((j + 1) * nx + i, q.x[2], q.y[2]) && v.node((j + 1) * nx + i + 1, q.x[3], q.y[3]);
  if (!q.ok) return false;
  plausibility::Span sx, sy;
  if (!plausibility::cell_region(v, i, j, q, sx, sy, memo)) return true;  // off the detector
  std::int64_t s_q[2], t_q[2];
  if (!plausibility::scale_q16(sx.lo - q.x[0], inv_cell, 20, s_q[0]) ||
      !plausibility::scale_q16(sx.hi - q.x[0], inv_cell, 20, s_q[1]) ||
      !plausibility::scale_q16(sy.lo - q.y[0], inv_cell, 20, t_q[0]) ||
      !plausibility::scale_q16(sy.hi - q.y[0], inv_cell, 20, t_q[1])) {
    return false;
  }
  const double q20 = std::ldexp(1.0, -20);
  const double s[2] = {static_cast<double>(s_q[0]) * q20, static_cast<double>(s_q[1]) * q20};
  const double t[2] = {static_cast<double>(t_q[0]) * q20, static_cast<double>(t_q[1]) * q20};
  const double inv = std::ldexp(static_cast<double>(inv_cell.m), -inv_cell.shift);
  const double S = std::fmax(std::fabs(s[0]), std::fabs(s[1])), T = std::fmax(std::fabs(t[0]), std::fabs(t[1]));
  const double eps_s = std::ldexp(1.0, -21) + S * std::ldexp(1.0, -31) + std::ldexp(1.0, -17) * inv;
  const double eps_t = std::ldexp(1.0, -21) + T * std::ldexp(1.0, -31) + std::ldexp(1.0, -17) * inv;
  std::int64_t gx[4], gy[4];
  const std::size_t base = v.h->geometry.cell_index + common::sc::kPerCellScalars * static_cast<std::size_t>(c);
  for (std::size_t m = 0; m < 4u; ++m) {
    if (!v.coef(base + m, gx[m]) || !v.coef(base + 4u + m, gy[m])) return false;
  }
  out = std::hypot(cell_rounding_px(gx, s, t, eps_s, eps_t), cell_rounding_px(gy, s, t, eps_s, eps_t));
  return true;
}

}  // namespace detail

/// The largest cell-term rounding of the fixed-point runtime over the
/// table's enabled cells (px in the image plane; see above). -1 if the
/// bytes are not a table whose header parses and whose numbers can be read.
inline double fixed_cell_rounding_px(const std::uint8_t* bytes, std::size_t len) {
  common::TableHeader h;
  if (common::parse_table_header(bytes, len, h) != common::TableStatus::kOk) return -1.0;
  const detail::plausibility::StoredTable v{bytes, &h};
  detail::ScaledMul inv_cell{};
  if (!v.mul(common::sc::kInvCell, inv_cell)) return -1.0;
  detail::plausibility::LineMeanMemo memo;
  double worst = 0.0;
  for (std::int32_t j = 0; j + 1 < h.ny; ++j) {  // bounded by the format's mesh limit
    for (std::int32_t i = 0; i + 1 < h.nx; ++i) {
      double e = 0.0;
      if (!detail::cell_rounding_bound(v, inv_cell, i, j, memo, e)) return -1.0;
      worst = std::fmax(worst, e);
    }
  }
  return worst;
}

/// Bound (a) for fixed point (arcsec): its Q16 centroid against double on
/// that Q16 value, with a focal length of f_px (the table's or a frame's),
/// cell_rounding_px from fixed_cell_rounding_px.
inline double fixed_arithmetic_bound_arcsec(double cell_rounding_px, double f_px) {
  return kFixedArithmeticArcsec + cell_rounding_px * 206264.80624709636 / f_px;
}

}  // namespace starcal::flight
