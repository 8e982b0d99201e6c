#include "starcal/ground/models/radial_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

namespace starcal::ground {

Eigen::Vector2d radial_correction(const RadialModel& m, double x, double y) {
  const double ux = x - m.centre_x, uy = y - m.centre_y;
  const double r2 = (ux * ux + uy * uy) * m.inv_scale * m.inv_scale;
  const double g = m.k[0] * r2 + m.k[1] * r2 * r2 + m.k[2] * r2 * r2 * r2;
  return {ux * g, uy * g};
}

namespace {

/// For a given distortion centre, k1..k3 are a linear least-squares problem
/// (both coordinates of every node in one system); returns the residuals.
struct RadialAboutCentre {
  const std::vector<const NodeResidual*>& nodes;
  double inv_scale;

  Eigen::Vector3d solve_k(double cx, double cy, Eigen::VectorXd* residual) const {
    Eigen::MatrixXd M(2 * static_cast<Eigen::Index>(nodes.size()), 3);
    Eigen::VectorXd rhs(M.rows());
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(2 * k);
      const double ux = nodes[k]->x_px - cx, uy = nodes[k]->y_px - cy;
      const double r2 = (ux * ux + uy * uy) * inv_scale * inv_scale;
      M(i, 0) = ux * r2;
      M(i, 1) = ux * r2 * r2;
      M(i, 2) = ux * r2 * r2 * r2;
      M(i + 1, 0) = uy * r2;
      M(i + 1, 1) = uy * r2 * r2;
      M(i + 1, 2) = uy * r2 * r2 * r2;
      rhs[i] = nodes[k]->dx_px;
      rhs[i + 1] = nodes[k]->dy_px;
    }
    const Eigen::Vector3d k = M.colPivHouseholderQr().solve(rhs);
    if (residual != nullptr) *residual = rhs - M * k;
    return k;
  }
};

/// Variable projection: Levenberg–Marquardt over the centre alone, with the
/// k's eliminated linearly for each trial centre.
struct CentreFunctor {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  const RadialAboutCentre* problem;
  double scale_px;  // the centre is optimised in units of scale_px for conditioning

  int inputs() const { return 2; }
  int values() const { return static_cast<int>(2 * problem->nodes.size()); }
  int operator()(const Eigen::VectorXd& c, Eigen::VectorXd& fvec) const {
    problem->solve_k(c[0] * scale_px, c[1] * scale_px, &fvec);
    return 0;
  }
};

}  // namespace

RadialModel fit_radial(const ResidualField& field) {
  RadialModel m;
  const double x0 = field.intrinsics.x0_px, y0 = field.intrinsics.y0_px;
  std::vector<const NodeResidual*> used;
  double rmax = 0.0;
  for (const auto& n : field.nodes) {
    if (!n.present) continue;
    used.push_back(&n);
    rmax = std::max(rmax, std::hypot(n.x_px - x0, n.y_px - y0));
  }
  if (used.size() < 3 || !(rmax > 0.0)) throw std::runtime_error("radial fit: fewer than 3 nodes");
  m.inv_scale = 1.0 / rmax;
  const RadialAboutCentre problem{used, m.inv_scale};

  // The radial formula's centre is its own parameter (the distortion centre),
  // not forced onto the fitted principal point: over a ±3° core the principal
  // point is poorly determined (x0 trades against φ2, y0 against φ1), and a
  // radial model with no linear term cannot absorb that error otherwise.
  // Fewer than 5 nodes cannot pin 5 parameters: keep the principal point then.
  Eigen::VectorXd fixed_res;
  Eigen::Vector3d k = problem.solve_k(x0, y0, &fixed_res);
  m.centre_x = x0;
  m.centre_y = y0;
  if (used.size() >= 5) {
    CentreFunctor f{&problem, rmax};
    Eigen::NumericalDiff<CentreFunctor> nd(f);
    Eigen::LevenbergMarquardt<Eigen::NumericalDiff<CentreFunctor>> lm(nd);
    Eigen::VectorXd c(2);
    c << x0 / rmax, y0 / rmax;
    lm.minimize(c);
    Eigen::VectorXd free_res;
    const Eigen::Vector3d k_free = problem.solve_k(c[0] * rmax, c[1] * rmax, &free_res);
    // Keep the free centre only when it is finite, near the field, and better.
    const bool near = std::hypot(c[0] * rmax - x0, c[1] * rmax - y0) < rmax;
    if (c.allFinite() && k_free.allFinite() && near && free_res.squaredNorm() < fixed_res.squaredNorm()) {
      m.centre_x = c[0] * rmax;
      m.centre_y = c[1] * rmax;
      k = k_free;
    }
  }
  m.k = {k[0], k[1], k[2]};
  return m;
}

}  // namespace starcal::ground
