#include "starcal/ground/fit/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/models/zone_model.hpp"
#include "starcal/ground/models/polynomial_model.hpp"

namespace starcal::ground {

AxisFigures three_sigma(std::span<const Eigen::Vector2d> e) {
  AxisFigures f;
  f.points = e.size();
  if (e.empty()) return f;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& v : e) mean += v;
  mean /= static_cast<double>(e.size());
  Eigen::Vector2d ss = Eigen::Vector2d::Zero();
  for (const auto& v : e) ss += (v - mean).cwiseAbs2();
  const double n1 = e.size() > 1 ? static_cast<double>(e.size() - 1) : 1.0;
  f.x_3sigma_arcsec = 3.0 * std::sqrt(ss.x() / n1) * kArcsecPerRad;
  f.y_3sigma_arcsec = 3.0 * std::sqrt(ss.y() / n1) * kArcsecPerRad;
  f.x_mean_arcsec = mean.x() * kArcsecPerRad;
  f.y_mean_arcsec = mean.y() * kArcsecPerRad;
  for (const auto& v : e) {
    f.x_max_arcsec = std::max(f.x_max_arcsec, std::abs(v.x()) * kArcsecPerRad);
    f.y_max_arcsec = std::max(f.y_max_arcsec, std::abs(v.y()) * kArcsecPerRad);
  }
  return f;
}

Eigen::Vector3d reference_vector(const Alignment& a, double az_deg, double el_deg) {
  // Eq. 9 normalises (−(x_id − x0), −(y_id − y0), f), which is w/|w| for w = A·v.
  return (alignment_matrix(a) * turntable_direction(az_deg * kDegToRad, el_deg * kDegToRad)).normalized();
}

std::vector<Eigen::Vector2d> angle_errors(const DistortionModel& model, const Intrinsics& in, const Alignment& a,
                                          std::span<const EvalPoint> points) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  const Eigen::Matrix3d A = alignment_matrix(a);
  for (const auto& p : points) {
    const Eigen::Vector3d lr = (A * turntable_direction(p.azimuth_deg * kDegToRad, p.elevation_deg * kDegToRad)).normalized();
    const Eigen::Vector2d d = model.correction(p.x_px, p.y_px);
    const Eigen::Vector3d lc = star_vector(in, p.x_px + d.x(), p.y_px + d.y());
    out.push_back(angle_error(lr, lc));
  }
  return out;
}

BoundaryJump boundary_jump(const CalibrationModel& model, int per_edge) {
  const ZoneMesh& m = model.mesh;
  BoundaryJump out;
  auto enabled = [&](int i, int j) { return (m.cell_flags[static_cast<std::size_t>(j * (m.nx - 1) + i)] & kCellDisabled) == 0; };
  auto nx_ = [&](int i, int j) { return m.node_x[static_cast<std::size_t>(j * m.nx + i)]; };
  auto ny_ = [&](int i, int j) { return m.node_y[static_cast<std::size_t>(j * m.nx + i)]; };
  double ss = 0.0;
  auto sample_edge = [&](double ax, double ay, double bx, double by, int c1i, int c1j, int c2i, int c2j) {
    const int edge = static_cast<int>(out.edges++);
    for (int k = 1; k <= per_edge; ++k) {
      const double t = static_cast<double>(k) / (per_edge + 1);
      const double x = ax + t * (bx - ax), y = ay + t * (by - ay);
      const Eigen::Vector2d p = polynomial_correction(model.polynomial, x, y);
      const Eigen::Vector2d d1 = p + cell_term(m, c1i, c1j, x, y);
      const Eigen::Vector2d d2 = p + cell_term(m, c2i, c2j, x, y);
      const Eigen::Vector3d l1 = star_vector(model.intrinsics, x + d1.x(), y + d1.y());
      const Eigen::Vector3d l2 = star_vector(model.intrinsics, x + d2.x(), y + d2.y());
      const double ang = std::atan2(l1.cross(l2).norm(), l1.dot(l2)) * kArcsecPerRad;
      out.samples.push_back({x, y, ang, edge});
      ss += ang * ang;
      out.max_arcsec = std::max(out.max_arcsec, ang);
    }
  };
  // Vertical edges between cells (i-1, j) and (i, j): nodes (i, j)-(i, j+1).
  for (int j = 0; j + 1 < m.ny; ++j) {
    for (int i = 1; i + 1 < m.nx; ++i) {
      if (!enabled(i - 1, j) || !enabled(i, j)) continue;
      sample_edge(nx_(i, j), ny_(i, j), nx_(i, j + 1), ny_(i, j + 1), i - 1, j, i, j);
    }
  }
  // Horizontal edges between cells (i, j-1) and (i, j): nodes (i, j)-(i+1, j).
  for (int j = 1; j + 1 < m.ny; ++j) {
    for (int i = 0; i + 1 < m.nx; ++i) {
      if (!enabled(i, j - 1) || !enabled(i, j)) continue;
      sample_edge(nx_(i, j), ny_(i, j), nx_(i + 1, j), ny_(i + 1, j), i, j - 1, i, j);
    }
  }
  if (!out.samples.empty()) {
    out.rms_arcsec = std::sqrt(ss / static_cast<double>(out.samples.size()));
    out.three_sigma_arcsec = 3.0 * out.rms_arcsec;
  }
  return out;
}

}  // namespace starcal::ground
