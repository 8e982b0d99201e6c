// The naive baseline of issue 5 (b): seed eqs. 7–10 written the way they read,
// straight from the ground's CalibrationModel, in double:
//   - the 9 monomials of eq. 7 with std::pow,
//   - the cell by linear search over every cell with an exact
//     point-in-quadrilateral test (first hit wins); a point in no cell takes
//     the cell whose centre is nearest (the naive rim rule),
//   - the local bilinear term of eq. 8, then eq. 10 with std::pow and std::sqrt.
// Same model, same answer as the flight runtime inside the mesh (checked by the
// bench at start-up); only the way it is computed differs.
#pragma once

#include <array>
#include <cmath>
#include <limits>

#include "starcal/ground/core/calibration_model.hpp"

namespace starcal::bench {

struct NaiveVector {
  double v[3];
  int cell;
};

inline NaiveVector naive_correct(const ground::CalibrationModel& m, double x, double y) {
  static constexpr std::array<int, 9> ex{1, 0, 2, 1, 0, 3, 2, 1, 0};
  static constexpr std::array<int, 9> ey{0, 1, 0, 1, 2, 0, 1, 2, 3};
  const auto& p = m.polynomial;
  const double xn = (x - p.centre_x) * p.inv_scale;
  const double yn = (y - p.centre_y) * p.inv_scale;
  double dx = 0.0, dy = 0.0;
  for (int k = 0; k < 9; ++k) {
    const double mono = std::pow(xn, ex[k]) * std::pow(yn, ey[k]);
    dx += p.rx[k] * mono;
    dy += p.ry[k] * mono;
  }
  const auto& z = m.mesh;
  const int cx = z.nx - 1, cy = z.ny - 1;
  auto nxp = [&](int i, int j) { return z.node_x[static_cast<std::size_t>(j * z.nx + i)]; };
  auto nyp = [&](int i, int j) { return z.node_y[static_cast<std::size_t>(j * z.nx + i)]; };
  int found = -1;
  for (int j = 0; j < cy && found < 0; ++j) {
    for (int i = 0; i < cx; ++i) {
      // Corners counter-clockwise in (x right, y down) pixel axes: (i,j) (i+1,j) (i+1,j+1) (i,j+1).
      const double qx[4] = {nxp(i, j), nxp(i + 1, j), nxp(i + 1, j + 1), nxp(i, j + 1)};
      const double qy[4] = {nyp(i, j), nyp(i + 1, j), nyp(i + 1, j + 1), nyp(i, j + 1)};
      bool inside = true;
      for (int e = 0; e < 4 && inside; ++e) {
        const int n = (e + 1) % 4;
        const double cross = (qx[n] - qx[e]) * (y - qy[e]) - (qy[n] - qy[e]) * (x - qx[e]);
        inside = cross >= 0.0;
      }
      if (inside) {
        found = j * cx + i;
        break;
      }
    }
  }
  if (found < 0) {
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < cy; ++j)
      for (int i = 0; i < cx; ++i) {
        const double mx = 0.25 * (nxp(i, j) + nxp(i + 1, j) + nxp(i, j + 1) + nxp(i + 1, j + 1));
        const double my = 0.25 * (nyp(i, j) + nyp(i + 1, j) + nyp(i, j + 1) + nyp(i + 1, j + 1));
        const double d = std::pow(x - mx, 2) + std::pow(y - my, 2);
        if (d < best) {
          best = d;
          found = j * cx + i;
        }
      }
  }
  const int ci = found % cx, cj = found / cx;
  const auto c = static_cast<std::size_t>(found);
  if (!(z.cell_flags[c] & ground::kCellDisabled)) {
    const double s = (x - nxp(ci, cj)) * z.inv_cell_size;
    const double t = (y - nyp(ci, cj)) * z.inv_cell_size;
    dx += z.gx[c][0] + z.gx[c][1] * s + z.gx[c][2] * t + z.gx[c][3] * s * t;
    dy += z.gy[c][0] + z.gy[c][1] * s + z.gy[c][2] * t + z.gy[c][3] * s * t;
  }
  const auto& in = m.intrinsics;
  const double lx = -(x + dx - in.x0_px), ly = -(y + dy - in.y0_px), lz = in.f_px;
  const double norm = std::sqrt(std::pow(lx, 2) + std::pow(ly, 2) + std::pow(lz, 2));
  return NaiveVector{{lx / norm, ly / norm, lz / norm}, found};
}

}  // namespace starcal::bench
