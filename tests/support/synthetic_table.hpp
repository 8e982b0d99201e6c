// The tests' one table builder: a synthetic model (a rotated, distorted mesh,
// or a regular, slightly warped one) packed with the common/ encoder only (no
// Eigen, no ground code: the flight tests also run under qemu-user), and an
// independent double reference of the correction with an exhaustive
// point-in-quadrilateral cell search.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <random>
#include <vector>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/cell_flags.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/common/table_encoder.hpp"
#include "starcal/common/thermal_model.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"
#include "support/table_seal.hpp"

namespace starcal::common {
inline std::ostream& operator<<(std::ostream& os, TableStatus s) { return os << table_status_name(s); }
}  // namespace starcal::common

namespace starcal::testing {

struct SyntheticModel {
  std::uint16_t width = 1024, height = 1024;
  std::uint16_t nx = 10, ny = 10;
  double f = 2900.0, x0 = 515.3, y0 = 508.7;
  double centre_x = 515.3, centre_y = 508.7, inv_scale = 1.0 / 512.0;
  double rx[9] = {}, ry[9] = {};
  double inv_cell = 0.01;
  std::vector<double> node_x, node_y, gx, gy;
  std::vector<std::uint8_t> flags;
  double guess[6] = {};
  std::uint8_t lookup_steps = 3;
  bool has_scurve = false;  ///< scurve is written as an S-curve block (format version 2)
  common::ScurveModel scurve{};
  bool has_thermal = false;  ///< thermal is written as a thermal block (format version 2)
  common::ThermalModel thermal{};

  std::size_t cells() const { return static_cast<std::size_t>(nx - 1) * static_cast<std::size_t>(ny - 1); }
};

struct MeshShape {
  double rotation = 0.0176;   // rad
  double spacing = 100.0;     // px between nodes
  double distortion = 2e-7;   // radial k: r' = r (1 + k r²)
  double skew = 1e-4;         // non-axisymmetric term
  double jitter = 0.0;        // px of random node noise
  double cx = 512.0, cy = 512.0;
};

inline SyntheticModel make_model(std::uint16_t nx, std::uint16_t ny, const MeshShape& shape, std::uint32_t seed) {
  SyntheticModel m;
  m.nx = nx;
  m.ny = ny;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double c = std::cos(shape.rotation), s = std::sin(shape.rotation);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double gxl = (i - (nx - 1) / 2.0) * shape.spacing;
      const double gyl = (j - (ny - 1) / 2.0) * shape.spacing;
      double px = c * gxl - s * gyl;
      double py = s * gxl + c * gyl;
      const double r2 = px * px + py * py;
      px *= 1.0 + shape.distortion * r2;
      py *= 1.0 + shape.distortion * r2;
      px += shape.skew * py * py * 1e-2;
      py += shape.skew * px * px * 1e-2 * 0.5;
      m.node_x.push_back(shape.cx + px + shape.jitter * u(rng));
      m.node_y.push_back(shape.cy + py + shape.jitter * u(rng));
    }
  }
  for (int k = 0; k < 9; ++k) {
    const double scale = k < 2 ? 3.0 : (k < 5 ? 1.5 : 0.8);
    m.rx[k] = scale * u(rng);
    m.ry[k] = scale * u(rng);
  }
  m.inv_cell = 1.0 / shape.spacing;
  for (std::size_t cidx = 0; cidx < m.cells(); ++cidx) {
    for (int k = 0; k < 4; ++k) {
      m.gx.push_back(0.4 * u(rng));
      m.gy.push_back(0.4 * u(rng));
    }
    m.flags.push_back(0u);
  }
  common::fit_index_guess(m.node_x.data(), m.node_y.data(), nx, ny, m.guess);
  return m;
}

inline SyntheticModel default_model(std::uint32_t seed = 1u) { return make_model(10, 10, MeshShape{}, seed); }

inline common::TableSource source_of(const SyntheticModel& m) {
  common::TableSource s;
  s.detector_width = m.width;
  s.detector_height = m.height;
  s.nx = m.nx;
  s.ny = m.ny;
  s.centre_x = m.centre_x;
  s.centre_y = m.centre_y;
  s.inv_scale = m.inv_scale;
  s.rx = m.rx;
  s.ry = m.ry;
  s.f = m.f;
  s.x0 = m.x0;
  s.y0 = m.y0;
  for (int k = 0; k < 6; ++k) s.guess[k] = m.guess[k];
  s.inv_cell = m.inv_cell;
  s.node_x = m.node_x.data();
  s.node_y = m.node_y.data();
  s.gx = m.gx.data();
  s.gy = m.gy.data();
  s.cell_flags = m.flags.data();
  s.lookup_steps = m.lookup_steps;
  s.scurve = m.has_scurve ? &m.scurve : nullptr;
  s.thermal = m.has_thermal ? &m.thermal : nullptr;
  return s;
}

/// A known analytic pixel-phase bias, sawtooth-like (two odd harmonics, the
/// shape a centre of gravity over a few pixels gives): per axis
///   c(p) = -A·(sin 2πp + 0.3·sin 4πp)·(1 + 0.5·rho2),  A = amp_x or amp_y (px),
/// sampled in `bins` bins, centred on (cx, cy), rho2 = 1 at radius `radius`.
inline common::ScurveModel sawtooth_scurve(std::uint16_t bins, double amp_x, double amp_y, double cx, double cy,
                                           double radius) {
  common::ScurveModel s;
  s.bins = bins;
  s.centre_x_px = cx;
  s.centre_y_px = cy;
  s.inv_radius2 = 1.0 / (radius * radius);
  const double kTwoPi = 6.283185307179586;
  for (std::uint16_t k = 0; k < bins; ++k) {
    const double p = static_cast<double>(k) / bins;
    const double shape = -(std::sin(kTwoPi * p) + 0.3 * std::sin(2.0 * kTwoPi * p));
    s.x_base[k] = amp_x * shape;
    s.x_slope[k] = 0.5 * amp_x * shape;
    s.y_base[k] = amp_y * shape;
    s.y_slope[k] = 0.5 * amp_y * shape;
  }
  return s;
}

/// The model with zero cell terms. The synthetic cell terms are random per
/// cell, so the zone correction jumps by up to ~1 px across a cell edge; a
/// comparison of two runtimes whose inputs differ by a rounding (float,
/// fixed point, or one S-curve evaluation against another) then fails for
/// the rare centroid within that rounding of an edge. A fitted table's cell
/// terms agree across edges to the residual level.
inline SyntheticModel without_cell_terms(SyntheticModel m) {
  for (double& g : m.gx) g = 0.0;
  for (double& g : m.gy) g = 0.0;
  return m;
}

/// The default model with the default S-curve (12 bins, about 0.05 px).
inline SyntheticModel default_scurve_model(std::uint32_t seed = 1u) {
  SyntheticModel m = make_model(10, 10, MeshShape{}, seed);
  m.has_scurve = true;
  m.scurve = sawtooth_scurve(12, 0.042, 0.036, m.centre_x, m.centre_y, 724.0);
  return m;
}

/// A regular nx x ny mesh over a W x H detector with a slight, smooth warp
/// (cells convex, not rectangles), a gentle polynomial and small per-cell
/// terms, the index guess exact for the unwarped lattice: a plain table for
/// the fault, store, command-line and fuzz tests.
struct RegularMesh {
  std::uint16_t width = 1024, height = 1024;
  std::uint16_t nx = 5, ny = 5;
  double margin = 12.0;  ///< px: the first node this far inside the detector edge
  double f = 2896.0, x0 = 509.25, y0 = 514.75;
  double poly_gain = 1.0;  ///< scales the polynomial coefficients
  double cell_gain = 1.0;  ///< scales the per-cell coefficients
  std::uint8_t lookup_steps = 2;
  int flagged_cell = -1;  ///< one cell flagged as having a synthesised corner (-1: none)
};

inline SyntheticModel regular_model(const RegularMesh& s) {
  SyntheticModel m;
  m.width = s.width;
  m.height = s.height;
  m.nx = s.nx;
  m.ny = s.ny;
  m.f = s.f;
  m.x0 = m.centre_x = s.x0;
  m.y0 = m.centre_y = s.y0;
  m.inv_scale = 2.0 / s.width;
  m.lookup_steps = s.lookup_steps;
  const double x_first = s.margin, y_first = s.margin;
  const double dx = (s.width - 1.0 - 2.0 * s.margin) / (s.nx - 1);
  const double dy = (s.height - 1.0 - 2.0 * s.margin) / (s.ny - 1);
  m.inv_cell = 1.0 / (dx > dy ? dx : dy);
  const double rx[9] = {0.8, -0.35, 0.6, 0.12, -0.2, 0.9, -0.05, 0.3, 0.07};
  const double ry[9] = {-0.25, 0.7, 0.1, -0.4, 0.5, 0.02, 0.85, -0.1, 0.4};
  for (int k = 0; k < 9; ++k) {
    m.rx[k] = s.poly_gain * rx[k];
    m.ry[k] = s.poly_gain * ry[k];
  }
  const double guess[6] = {1.0 / dx, 0.0, -x_first / dx, 0.0, 1.0 / dy, -y_first / dy};
  for (int k = 0; k < 6; ++k) m.guess[k] = guess[k];
  for (std::size_t j = 0; j < s.ny; ++j) {
    for (std::size_t i = 0; i < s.nx; ++i) {
      const double wx = 0.8 * std::sin(0.7 * static_cast<double>(j) + 0.3 * static_cast<double>(i));
      const double wy = 0.8 * std::cos(0.5 * static_cast<double>(i) + 0.2 * static_cast<double>(j));
      m.node_x.push_back(x_first + dx * static_cast<double>(i) + wx);
      m.node_y.push_back(y_first + dy * static_cast<double>(j) + wy);
    }
  }
  for (std::size_t c = 0; c < m.cells(); ++c) {
    const double k = static_cast<double>(c % 7) - 3.0;
    const double gx[4] = {0.01 * k, 0.004, -0.003, 0.001 * k};
    const double gy[4] = {-0.008 * k, -0.002, 0.005, 0.0005};
    for (int t = 0; t < 4; ++t) {
      m.gx.push_back(s.cell_gain * gx[t]);
      m.gy.push_back(s.cell_gain * gy[t]);
    }
    const bool flagged = s.flagged_cell >= 0 && c == static_cast<std::size_t>(s.flagged_cell);
    m.flags.push_back(flagged ? std::uint8_t{common::kCellSynthesizedCorner} : std::uint8_t{0});
  }
  return m;
}


/// A temperature model of the paper's kind of lens, calibrated over
/// [-20, 60] °C around 20 °C: focal length +25 ppm/°C, principal point
/// 0.04 / -0.03 px/°C, every polynomial coefficient +0.4 %/°C, and (order 2)
/// a small curvature in each.
inline common::ThermalModel paper_thermal(const SyntheticModel& m, std::uint8_t order = 2) {
  common::ThermalModel t;
  t.reference_c = 20.0;
  t.lo_c = -20.0;
  t.hi_c = 60.0;
  t.order = order;
  const double q = order == 2 ? 1.0 : 0.0;
  t.d1[common::thp::kF] = 25e-6 * m.f;
  t.d2[common::thp::kF] = q * 2e-4;
  t.d1[common::thp::kX0] = 0.04;
  t.d2[common::thp::kX0] = q * -3e-4;
  t.d1[common::thp::kY0] = -0.03;
  t.d2[common::thp::kY0] = q * 2e-4;
  for (std::size_t k = 0; k < 9u; ++k) {
    t.d1[common::thp::kRx + k] = 0.004 * m.rx[k];
    t.d1[common::thp::kRy + k] = 0.004 * m.ry[k];
    t.d2[common::thp::kRx + k] = q * 2e-5 * m.rx[k];
    t.d2[common::thp::kRy + k] = q * -2e-5 * m.ry[k];
  }
  return t;
}

/// The default model with the paper-like temperature model.
inline SyntheticModel default_thermal_model(std::uint32_t seed = 1u, std::uint8_t order = 2) {
  SyntheticModel m = make_model(10, 10, MeshShape{}, seed);
  m.has_thermal = true;
  m.thermal = paper_thermal(m, order);
  return m;
}

/// The packed table of m in kind; empty if the encoder refuses it.
inline std::vector<std::uint8_t> pack(const SyntheticModel& m, common::ScalarKind kind) {
  const common::TableSource src = source_of(m);
  std::vector<std::uint8_t> out(common::encoded_table_size(src, kind));
  std::size_t written = 0;
  const common::EncodeError e = common::encode_table(src, kind, out.data(), out.size(), written);
  if (e != common::EncodeError::kNone) out.clear();
  return out;
}

/// The packed table of m in kind even where its mesh exceeds the format's
/// limits (a table every runtime must refuse): the encoder's body writer,
/// without the encoder's own dimension checks. Empty if a value cannot be
/// written.
inline std::vector<std::uint8_t> pack_beyond_limits(const SyntheticModel& m, common::ScalarKind kind) {
  const common::TableSource src = source_of(m);
  const std::size_t w = common::scalar_width(static_cast<std::uint8_t>(kind));
  std::vector<std::uint8_t> out(common::table_geometry(w, m.nx, m.ny).total_size);
  if (common::encode_table_body(src, kind, out.data(), out.size()) != common::EncodeError::kNone) out.clear();
  return out;
}

// ---- independent double reference -----------------------------------------

inline double side(double ax, double ay, double bx, double by, double px, double py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

/// All cells containing (x, y) by the exact test (edges inclusive): -1 if none.
/// Returns the first; `count` gets how many contain it.
inline int exact_cell(const SyntheticModel& m, double x, double y, int* count = nullptr) {
  int first = -1, n = 0;
  for (int j = 0; j + 1 < m.ny; ++j) {
    for (int i = 0; i + 1 < m.nx; ++i) {
      const std::size_t a = static_cast<std::size_t>(j * m.nx + i), b = a + 1, c = a + m.nx, d = c + 1;
      const auto& X = m.node_x;
      const auto& Y = m.node_y;
      if (side(X[a], Y[a], X[c], Y[c], x, y) <= 0 && side(X[b], Y[b], X[d], Y[d], x, y) >= 0 &&
          side(X[a], Y[a], X[b], Y[b], x, y) >= 0 && side(X[c], Y[c], X[d], Y[d], x, y) <= 0) {
        if (first < 0) first = j * (m.nx - 1) + i;
        ++n;
      }
    }
  }
  if (count != nullptr) *count = n;
  return first;
}

/// The rim rule of the ground's zone_correction: clamped lattice index from
/// the interior column / row means.
inline int rim_cell(const SyntheticModel& m, double x, double y) {
  int ci = 0, cj = 0;
  for (int c = 1; c <= m.nx - 2; ++c) {
    double s = 0.0;
    for (int j = 0; j < m.ny; ++j) s += m.node_x[static_cast<std::size_t>(j * m.nx + c)];
    if (s / m.ny <= x) ++ci;
  }
  for (int r = 1; r <= m.ny - 2; ++r) {
    double s = 0.0;
    for (int i = 0; i < m.nx; ++i) s += m.node_y[static_cast<std::size_t>(r * m.nx + i)];
    if (s / m.nx <= y) ++cj;
  }
  return cj * (m.nx - 1) + ci;
}

/// Whether cell index ci contains (x, y) (edges inclusive).
inline bool cell_contains(const SyntheticModel& m, int ci, double x, double y) {
  const int i = ci % (m.nx - 1), j = ci / (m.nx - 1);
  const std::size_t a = static_cast<std::size_t>(j * m.nx + i), b = a + 1, c = a + m.nx, d = c + 1;
  const auto& X = m.node_x;
  const auto& Y = m.node_y;
  return side(X[a], Y[a], X[c], Y[c], x, y) <= 0 && side(X[b], Y[b], X[d], Y[d], x, y) >= 0 &&
         side(X[a], Y[a], X[b], Y[b], x, y) >= 0 && side(X[c], Y[c], X[d], Y[d], x, y) <= 0;
}

/// Reference corrected pixel with the given cell (straightforward eq. 7 + 8).
inline void reference_correct(const SyntheticModel& m, int ci, double x, double y, double& xc, double& yc) {
  const double xn = (x - m.centre_x) * m.inv_scale, yn = (y - m.centre_y) * m.inv_scale;
  const double mono[9] = {xn, yn, xn * xn, xn * yn, yn * yn, xn * xn * xn, xn * xn * yn, xn * yn * yn, yn * yn * yn};
  double dx = 0, dy = 0;
  for (int k = 0; k < 9; ++k) {
    dx += m.rx[k] * mono[k];
    dy += m.ry[k] * mono[k];
  }
  const int i = ci % (m.nx - 1), j = ci / (m.nx - 1);
  const std::size_t a = static_cast<std::size_t>(j * m.nx + i), cell = static_cast<std::size_t>(ci);
  const double s = (x - m.node_x[a]) * m.inv_cell, t = (y - m.node_y[a]) * m.inv_cell;
  const double* gx = &m.gx[4 * cell];
  const double* gy = &m.gy[4 * cell];
  const bool disabled = (m.flags[cell] & starcal::common::kCellDisabled) != 0;
  if (!disabled) {
    dx += gx[0] + gx[1] * s + gx[2] * t + gx[3] * s * t;
    dy += gy[0] + gy[1] * s + gy[2] * t + gy[3] * s * t;
  }
  xc = x + dx;
  yc = y + dy;
}

inline void reference_vector(const SyntheticModel& m, double xc, double yc, double v[3]) {
  const double ex = -(xc - m.x0), ey = -(yc - m.y0), ez = m.f;
  const double n = std::sqrt(ex * ex + ey * ey + ez * ez);
  v[0] = ex / n;
  v[1] = ey / n;
  v[2] = ez / n;
}

/// Angle between two vectors, arcseconds (atan2 of |a x b| and a.b: exact for tiny angles).
inline double angle_arcsec(const double a[3], const double b[3]) {
  const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
  const double cr = std::sqrt(cx * cx + cy * cy + cz * cz);
  const double dt = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  return std::atan2(cr, dt) * 206264.80624709636;
}

}  // namespace starcal::testing
