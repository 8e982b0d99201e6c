#include "starcal/ground/models/zone_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

#include "starcal/ground/models/polynomial_model.hpp"

namespace starcal::ground {

namespace {

std::size_t node_at(const ZoneMesh& m, int i, int j) { return static_cast<std::size_t>(j * m.nx + i); }
std::size_t cell_at(const ZoneMesh& m, int i, int j) { return static_cast<std::size_t>(j * (m.nx - 1) + i); }

double cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

}  // namespace

bool cell_contains(const ZoneMesh& m, int i, int j, double x, double y) {
  const std::size_t c[4] = {node_at(m, i, j), node_at(m, i + 1, j), node_at(m, i + 1, j + 1), node_at(m, i, j + 1)};
  bool all_ge = true, all_le = true;
  for (int k = 0; k < 4; ++k) {
    const std::size_t a = c[k], b = c[(k + 1) % 4];
    const double z = cross(m.node_x[b] - m.node_x[a], m.node_y[b] - m.node_y[a], x - m.node_x[a], y - m.node_y[a]);
    all_ge = all_ge && z >= 0.0;
    all_le = all_le && z <= 0.0;
  }
  return all_ge || all_le;
}

Eigen::Vector2d cell_term(const ZoneMesh& m, int i, int j, double x, double y) {
  const std::size_t n = node_at(m, i, j);
  const std::size_t c = cell_at(m, i, j);
  if (m.cell_flags[c] & kCellDisabled) return Eigen::Vector2d::Zero();
  const double s = (x - m.node_x[n]) * m.inv_cell_size;
  const double t = (y - m.node_y[n]) * m.inv_cell_size;
  const auto& gx = m.gx[c];
  const auto& gy = m.gy[c];
  return {gx[0] + gx[1] * s + gx[2] * t + gx[3] * s * t, gy[0] + gy[1] * s + gy[2] * t + gy[3] * s * t};
}

ZoneCorrection zone_correction(const CalibrationModel& model, double x, double y) {
  const ZoneMesh& m = model.mesh;
  ZoneCorrection out;
  const Eigen::Vector2d p = polynomial_correction(model.polynomial, x, y);
  bool found = false;
  for (int j = 0; j < m.ny - 1 && !found; ++j) {
    for (int i = 0; i < m.nx - 1 && !found; ++i) {
      if (cell_contains(m, i, j, x, y)) {
        out.cell_i = i;
        out.cell_j = j;
        found = true;
      }
    }
  }
  if (!found) {
    // Clamp the lattice index (never "the nearest cell"): count interior columns/rows whose mean lies at or before the point.
    int ci = 0, cj = 0;
    for (int c = 1; c <= m.nx - 2; ++c) {
      double s = 0.0;
      for (int j = 0; j < m.ny; ++j) s += m.node_x[node_at(m, c, j)];
      if (s / m.ny <= x) ++ci;
    }
    for (int r = 1; r <= m.ny - 2; ++r) {
      double s = 0.0;
      for (int i = 0; i < m.nx; ++i) s += m.node_y[node_at(m, i, r)];
      if (s / m.nx <= y) ++cj;
    }
    out.cell_i = ci;
    out.cell_j = cj;
    out.extrapolated = true;
  }
  out.cell_flags = m.cell_flags[cell_at(m, out.cell_i, out.cell_j)];
  const Eigen::Vector2d c = cell_term(m, out.cell_i, out.cell_j, x, y);
  out.dx = p.x() + c.x();
  out.dy = p.y() + c.y();
  return out;
}

MeshOrientation find_mesh_orientation(const ResidualField& f) {
  // Mean centroid step along each lattice axis, from neighbouring present nodes.
  Eigen::Vector2d step_a = Eigen::Vector2d::Zero(), step_e = Eigen::Vector2d::Zero();
  auto at = [&](int ia, int ie) -> const NodeResidual& { return f.nodes[static_cast<std::size_t>(ia * f.n_el + ie)]; };
  for (int a = 0; a < f.n_az; ++a) {
    for (int e = 0; e < f.n_el; ++e) {
      const auto& n = at(a, e);
      if (!n.present) continue;
      if (a + 1 < f.n_az && at(a + 1, e).present) step_a += Eigen::Vector2d(at(a + 1, e).x_px - n.x_px, at(a + 1, e).y_px - n.y_px);
      if (e + 1 < f.n_el && at(a, e + 1).present) step_e += Eigen::Vector2d(at(a, e + 1).x_px - n.x_px, at(a, e + 1).y_px - n.y_px);
    }
  }
  MeshOrientation o;
  if (std::abs(step_a.x()) >= std::abs(step_e.x())) {
    o.transpose = false;
    o.flip_i = step_a.x() < 0.0;
    o.flip_j = step_e.y() < 0.0;
  } else {
    o.transpose = true;
    o.flip_i = step_e.x() < 0.0;
    o.flip_j = step_a.y() < 0.0;
  }
  return o;
}

int lattice_index(const ResidualField& f, const MeshOrientation& o, int i, int j) {
  const int nx = o.transpose ? f.n_el : f.n_az;
  const int ny = o.transpose ? f.n_az : f.n_el;
  const int ii = o.flip_i ? nx - 1 - i : i;
  const int jj = o.flip_j ? ny - 1 - j : j;
  const int ia = o.transpose ? jj : ii;
  const int ie = o.transpose ? ii : jj;
  return ia * f.n_el + ie;
}

Eigen::Vector2d synthesize_node(const PolynomialModel& poly, double ix, double iy) {
  // Fixed point of x = ideal − poly(x): the polynomial's gradient is far below 1.
  Eigen::Vector2d x(ix, iy);
  for (int it = 0; it < 100; ++it) {
    const Eigen::Vector2d next = Eigen::Vector2d(ix, iy) - polynomial_correction(poly, x.x(), x.y());
    const double step = (next - x).norm();
    x = next;
    if (step < 1e-13) break;
  }
  return x;
}

namespace {

/// The mesh nodes in mesh order, and each node's residual after the
/// polynomial (ex, ey). A node missing from the campaign is synthesized on
/// the polynomial (zero residual) and listed in build.synthesized_nodes.
void place_nodes(const ResidualField& f, const MeshOrientation& o, const PolynomialModel& poly, ZoneMesh& m,
                 std::vector<double>& ex, std::vector<double>& ey, MeshBuild& build) {
  for (int j = 0; j < m.ny; ++j) {
    for (int i = 0; i < m.nx; ++i) {
      const int li = lattice_index(f, o, i, j);
      const NodeResidual& n = f.nodes[static_cast<std::size_t>(li)];
      const std::size_t k = node_at(m, i, j);
      if (n.present) {
        m.node_x[k] = n.x_px;
        m.node_y[k] = n.y_px;
        const Eigen::Vector2d p = polynomial_correction(poly, n.x_px, n.y_px);
        ex[k] = n.dx_px - p.x();
        ey[k] = n.dy_px - p.y();
      } else {
        const Eigen::Vector2d s = synthesize_node(poly, n.ideal_x_px, n.ideal_y_px);
        m.node_x[k] = s.x();
        m.node_y[k] = s.y();
        m.node_synthesized[k] = 1;
        ex[k] = 0.0;  // by construction: ideal − s = poly(s)
        ey[k] = 0.0;
        build.synthesized_nodes.push_back(li);
      }
    }
  }
}

/// The inverse cell size: one over the mean distance between neighbouring nodes.
double inverse_cell_size(const ZoneMesh& m) {
  double sum = 0.0;
  int count = 0;
  for (int j = 0; j < m.ny; ++j) {
    for (int i = 0; i < m.nx; ++i) {
      if (i + 1 < m.nx) {
        sum += std::hypot(m.node_x[node_at(m, i + 1, j)] - m.node_x[node_at(m, i, j)], m.node_y[node_at(m, i + 1, j)] - m.node_y[node_at(m, i, j)]);
        ++count;
      }
      if (j + 1 < m.ny) {
        sum += std::hypot(m.node_x[node_at(m, i, j + 1)] - m.node_x[node_at(m, i, j)], m.node_y[node_at(m, i, j + 1)] - m.node_y[node_at(m, i, j)]);
        ++count;
      }
    }
  }
  if (!(sum > 0.0)) throw std::runtime_error("zone mesh: all nodes coincide");
  return count / sum;
}

/// A cell must be a proper convex quadrilateral: the orientation of its 4
/// corners (in the order around the cell) agrees.
bool is_convex_cell(const ZoneMesh& m, const std::size_t (&corners)[4]) {
  const std::size_t q[4] = {corners[0], corners[1], corners[3], corners[2]};
  int pos = 0, neg = 0;
  for (int k = 0; k < 4; ++k) {
    const std::size_t a = q[k], b = q[(k + 1) % 4], d = q[(k + 2) % 4];
    const double z = cross(m.node_x[b] - m.node_x[a], m.node_y[b] - m.node_y[a], m.node_x[d] - m.node_x[b], m.node_y[d] - m.node_y[b]);
    pos += z > 0.0;
    neg += z < 0.0;
  }
  return pos == 4 || neg == 4;
}

/// Cell (i, j)'s bilinear correction (eq. 8) through the residuals at its 4
/// corners; the cell is disabled (listed in build.disabled_cells) when it is
/// not convex or the 4 corners do not determine the terms.
void fit_cell(ZoneMesh& m, int i, int j, const std::vector<double>& ex, const std::vector<double>& ey, MeshBuild& build) {
  const std::size_t c = cell_at(m, i, j);
  const std::size_t corners[4] = {node_at(m, i, j), node_at(m, i + 1, j), node_at(m, i, j + 1), node_at(m, i + 1, j + 1)};
  const std::size_t origin = corners[0];
  Eigen::Matrix4d M;
  Eigen::Vector4d bx, by;
  bool synthesized = false;
  for (int k = 0; k < 4; ++k) {
    const std::size_t n = corners[k];
    const double s = (m.node_x[n] - m.node_x[origin]) * m.inv_cell_size;
    const double t = (m.node_y[n] - m.node_y[origin]) * m.inv_cell_size;
    M.row(k) << 1.0, s, t, s * t;  // eq. 8's [x y xy 1] in local coordinates
    bx[k] = ex[n];
    by[k] = ey[n];
    synthesized = synthesized || m.node_synthesized[n] != 0;
  }
  if (synthesized) m.cell_flags[c] |= kCellSynthesizedCorner;
  const Eigen::FullPivLU<Eigen::Matrix4d> lu(M);
  if (!is_convex_cell(m, corners) || !lu.isInvertible()) {
    m.cell_flags[c] |= kCellDisabled;
    build.disabled_cells.push_back(static_cast<int>(c));
    return;
  }
  const Eigen::Vector4d gx = lu.solve(bx), gy = lu.solve(by);
  m.gx[c] = {gx[0], gx[1], gx[2], gx[3]};
  m.gy[c] = {gy[0], gy[1], gy[2], gy[3]};
}

}  // namespace

ZoneMesh build_zone_mesh(const ResidualField& f, const PolynomialModel& poly, MeshBuild* info) {
  const MeshOrientation o = find_mesh_orientation(f);
  ZoneMesh m;
  m.nx = o.transpose ? f.n_el : f.n_az;
  m.ny = o.transpose ? f.n_az : f.n_el;
  if (m.nx < 2 || m.ny < 2) throw std::runtime_error("zone mesh: needs at least 2 x 2 nodes");
  const std::size_t nn = static_cast<std::size_t>(m.nx * m.ny);
  m.node_x.resize(nn);
  m.node_y.resize(nn);
  m.node_synthesized.assign(nn, 0);
  std::vector<double> ex(nn), ey(nn);  // post-polynomial residual at each node
  MeshBuild build;
  build.orientation = o;
  place_nodes(f, o, poly, m, ex, ey, build);
  m.inv_cell_size = inverse_cell_size(m);
  const std::size_t nc = static_cast<std::size_t>((m.nx - 1) * (m.ny - 1));
  m.gx.assign(nc, {0.0, 0.0, 0.0, 0.0});
  m.gy.assign(nc, {0.0, 0.0, 0.0, 0.0});
  m.cell_flags.assign(nc, 0);
  for (int j = 0; j + 1 < m.ny; ++j) {
    for (int i = 0; i + 1 < m.nx; ++i) fit_cell(m, i, j, ex, ey, build);
  }
  if (info != nullptr) *info = build;
  return m;
}

CalibrationModel fit_zone_model(const ResidualField& field, MeshBuild* info) {
  CalibrationModel m;
  m.intrinsics = field.intrinsics;
  m.alignment = field.alignment;
  m.polynomial = fit_polynomial(field);
  m.mesh = build_zone_mesh(field, m.polynomial, info);
  return m;
}

Eigen::Vector2d ZoneDistortion::correction(double x, double y) const {
  const ZoneCorrection z = zone_correction(model_, x, y);
  return {z.dx, z.dy};
}

std::string_view ZoneFitter::description() const {
  return "net zone division: polynomial + per-cell bilinear (eqs. 7-8)";
}
std::unique_ptr<DistortionModel> ZoneFitter::fit(const ResidualField& f) const {
  return std::make_unique<ZoneDistortion>(fit_zone_model(f));
}

}  // namespace starcal::ground
