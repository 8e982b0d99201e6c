// PROTOTYPE (issue 5): a batch path whose cell lookup is a cheap function of
// the coordinates, so that the per-star work vectorises. Not flight code: it
// lives in bench/ as a measured proposal for flight/corrector.hpp.
//
// Why: flight::correct_batch() is a loop over correct_star(), whose cell
// lookup is a data-dependent walk (affine guess + up to 3 moves, each with
// four edge tests on gathered nodes). Walks never vectorise, so the batch
// costs what one star per call costs.
//
// How: at load time (once per table), a uniform grid of kBin-px bins over the
// detector records, for every bin whose four corners the exact walk
// (flight::locate_cell) puts in the same cell with the same rim flag, that
// cell; cells are convex (the decoder refuses others) and so are the regions
// of the clamped rim rule, so the whole bin is in that cell. Other bins (an
// edge crosses them) record -1. The batch then does, per star, with no
// data-dependent control flow: bin index -> cell (one gather), the
// polynomial with broadcast coefficients, the cell term with its
// coefficients gathered from structure-of-arrays, eq. 10; g++ vectorises it
// (-O3 -march=native -fno-math-errno -fno-trapping-math). Stars in an
// edge-crossed bin are redone by the exact scalar path afterwards, so the
// answer is the flight runtime's own (checked by the bench at start-up).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "flight_access.hpp"

namespace starcal::bench {

inline constexpr int kBin = 4;              ///< px per bin
inline constexpr int kMaxBinsPerAxis = 512;  ///< detectors up to 2048 px at kBin = 4

template <typename S>
struct FastGrid {
  static constexpr std::size_t kCells = Table<S>::kMaxCells;
  S x_lo{}, y_lo{}, inv_bin{};
  std::int32_t bins_x = 0, bins_y = 0;
  std::int32_t cell[kMaxBinsPerAxis * kMaxBinsPerAxis];  ///< cell | 0x100 if extrapolated, or -1
  // Per-cell structure of arrays: node origin and the 8 coefficients.
  S ox[kCells], oy[kCells], gx0[kCells], gx1[kCells], gx2[kCells], gx3[kCells], gy0[kCells], gy1[kCells],
      gy2[kCells], gy3[kCells];
  std::int32_t status[kCells];  ///< kStarFlaggedCell when the cell is flagged
};

template <typename S>
struct FastOut {
  S x[kBatch], y[kBatch], vx[kBatch], vy[kBatch], vz[kBatch];
  std::int32_t cell[kBatch];
  std::int32_t status[kBatch];  // as wide as a float: g++ vectorises only then
  int fallbacks = 0;
};

template <typename S>
bool build_fast_grid(const Table<S>& t, FastGrid<S>& g) {
  const int w = t.info.detector_width, h = t.info.detector_height;
  g.bins_x = (w + kBin - 1) / kBin + 1;
  g.bins_y = (h + kBin - 1) / kBin + 1;
  if (g.bins_x > kMaxBinsPerAxis || g.bins_y > kMaxBinsPerAxis) return false;
  g.x_lo = t.det_lo_x;
  g.y_lo = t.det_lo_y;
  g.inv_bin = S(1) / S(kBin);
  for (int j = 0; j < g.bins_y; ++j) {
    for (int i = 0; i < g.bins_x; ++i) {
      std::int32_t code = -2;
      for (int c = 0; c < 4; ++c) {
        const S x = g.x_lo + S(kBin) * S(i + (c & 1));
        const S y = g.y_lo + S(kBin) * S(j + (c >> 1));
        const flight::CellHit hit = flight::locate_cell(t, x, y);
        const std::int32_t k = (hit.j * (t.info.nx - 1) + hit.i) | (hit.extrapolated ? 0x100 : 0);
        code = (code == -2 || code == k) ? k : -1;
      }
      g.cell[j * g.bins_x + i] = code;
    }
  }
  const int cells = (t.info.nx - 1) * (t.info.ny - 1);
  for (int c = 0; c < cells; ++c) {
    const int ci = c % (t.info.nx - 1), cj = c / (t.info.nx - 1);
    const int ni = cj * t.info.nx + ci;
    g.ox[c] = t.node_x[ni];
    g.oy[c] = t.node_y[ni];
    g.gx0[c] = t.cell[c].gx[0]; g.gx1[c] = t.cell[c].gx[1]; g.gx2[c] = t.cell[c].gx[2]; g.gx3[c] = t.cell[c].gx[3];
    g.gy0[c] = t.cell[c].gy[0]; g.gy1[c] = t.cell[c].gy[1]; g.gy2[c] = t.cell[c].gy[2]; g.gy3[c] = t.cell[c].gy[3];
    g.status[c] = t.cell_flags[c] != 0u ? common::kStarFlaggedCell : 0;
  }
  return true;
}

/// n <= kBatch stars from SoA inputs into SoA outputs.
template <typename S>
void fast_batch(const Table<S>& t, const FastGrid<S>& g, const S* __restrict x, const S* __restrict y, int n,
                FastOut<S>& o) {
  const S cx = t.centre_x, cy = t.centre_y, is = t.inv_scale, ic = t.inv_cell;
  const S a0 = t.rx[0], a1 = t.rx[1], a2 = t.rx[2], a3 = t.rx[3], a4 = t.rx[4], a5 = t.rx[5], a6 = t.rx[6],
          a7 = t.rx[7], a8 = t.rx[8];
  const S b0 = t.ry[0], b1 = t.ry[1], b2 = t.ry[2], b3 = t.ry[3], b4 = t.ry[4], b5 = t.ry[5], b6 = t.ry[6],
          b7 = t.ry[7], b8 = t.ry[8];
  const S x0 = t.x0, y0 = t.y0, f = t.f, ff = t.f * t.f;
  const S lox = t.det_lo_x, hix = t.det_hi_x, loy = t.det_lo_y, hiy = t.det_hi_y;
  const S bx_max = S(g.bins_x - 1), by_max = S(g.bins_y - 1);
  const std::int32_t bins_x = g.bins_x;
  n = std::min(n, kBatch);
  for (int k = 0; k < n; ++k) {
    const S xk = x[k], yk = y[k];
    // Bin of the star, clamped (off-detector stars land in a border bin, which
    // the clamped rim rule makes exact or -1).
    S fbx = (xk - g.x_lo) * g.inv_bin, fby = (yk - g.y_lo) * g.inv_bin;
    fbx = fbx > S(0) ? (fbx < bx_max ? fbx : bx_max) : S(0);
    fby = fby > S(0) ? (fby < by_max ? fby : by_max) : S(0);
    const std::int32_t code = g.cell[static_cast<std::int32_t>(fby) * bins_x + static_cast<std::int32_t>(fbx)];
    const std::int32_t cc = code < 0 ? 0 : (code & 0xFF);  // -1: redone exactly below
    // Eq. 7 (same association as flight::correct_star).
    const S xn = (xk - cx) * is, yn = (yk - cy) * is;
    const S x2 = xn * xn, y2 = yn * yn;
    const S dpx = xn * ((a0 + a2 * xn + a3 * yn) + (a5 * x2 + a7 * y2)) + yn * ((a1 + a4 * yn) + (a6 * x2 + a8 * y2));
    const S dpy = xn * ((b0 + b2 * xn + b3 * yn) + (b5 * x2 + b7 * y2)) + yn * ((b1 + b4 * yn) + (b6 * x2 + b8 * y2));
    // Eq. 8.
    const S s = (xk - g.ox[cc]) * ic, u = (yk - g.oy[cc]) * ic;
    const S dcx = (g.gx0[cc] + g.gx1[cc] * s) + u * (g.gx2[cc] + g.gx3[cc] * s);
    const S dcy = (g.gy0[cc] + g.gy1[cc] * s) + u * (g.gy2[cc] + g.gy3[cc] * s);
    const S xc = xk + (dpx + dcx), yc = yk + (dpy + dcy);
    // Eq. 10.
    const S ex = x0 - xc, ey = y0 - yc;
    const S inv = S(1) / std::sqrt(ex * ex + ey * ey + ff);
    o.x[k] = xc;
    o.y[k] = yc;
    o.vx[k] = ex * inv;
    o.vy[k] = ey * inv;
    o.vz[k] = f * inv;
    const bool off = !(xk >= lox && xk < hix && yk >= loy && yk < hiy);
    o.cell[k] = code;
    o.status[k] = static_cast<std::int32_t>(g.status[cc] | ((code & 0x100) ? common::kStarExtrapolated : 0) |
                                            (off ? common::kStarOffDetector : 0));
  }
  // Stars in edge-crossed bins (and non-finite input): the exact scalar path.
  int fallbacks = 0;
  for (int k = 0; k < n; ++k) {
    if (o.cell[k] >= 0 && std::isfinite(x[k]) && std::isfinite(y[k])) continue;
    const auto r = flight::correct_star(t, x[k], y[k]);
    o.x[k] = r.x_px;
    o.y[k] = r.y_px;
    o.vx[k] = r.v.x;
    o.vy[k] = r.v.y;
    o.vz[k] = r.v.z;
    o.status[k] = r.status;
    ++fallbacks;
  }
  o.fallbacks = fallbacks;
}

}  // namespace starcal::bench
