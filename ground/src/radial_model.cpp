#include "starcal/ground/radial_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

namespace starcal::ground {

Eigen::Vector2d radial_correction(const RadialModel& m, double x, double y) {
  const double ux = x - m.centre_x, uy = y - m.centre_y;
  const double r2 = (ux * ux + uy * uy) * m.inv_scale * m.inv_scale;
  const double g = m.k[0] * r2 + m.k[1] * r2 * r2 + m.k[2] * r2 * r2 * r2;
  return {ux * g, uy * g};
}

RadialModel fit_radial(const ResidualField& field) {
  RadialModel m;
  m.centre_x = field.intrinsics.x0_px;
  m.centre_y = field.intrinsics.y0_px;
  std::vector<const NodeResidual*> used;
  double rmax = 0.0;
  for (const auto& n : field.nodes) {
    if (!n.present) continue;
    used.push_back(&n);
    rmax = std::max(rmax, std::hypot(n.x_px - m.centre_x, n.y_px - m.centre_y));
  }
  if (used.size() < 3 || !(rmax > 0.0)) throw std::runtime_error("radial fit: fewer than 3 nodes");
  m.inv_scale = 1.0 / rmax;
  // Both coordinates of every node in one least-squares problem.
  Eigen::MatrixXd M(2 * static_cast<Eigen::Index>(used.size()), 3);
  Eigen::VectorXd rhs(M.rows());
  for (std::size_t k = 0; k < used.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(2 * k);
    const double ux = used[k]->x_px - m.centre_x, uy = used[k]->y_px - m.centre_y;
    const double r2 = (ux * ux + uy * uy) * m.inv_scale * m.inv_scale;
    M(i, 0) = ux * r2;
    M(i, 1) = ux * r2 * r2;
    M(i, 2) = ux * r2 * r2 * r2;
    M(i + 1, 0) = uy * r2;
    M(i + 1, 1) = uy * r2 * r2;
    M(i + 1, 2) = uy * r2 * r2 * r2;
    rhs[i] = used[k]->dx_px;
    rhs[i + 1] = used[k]->dy_px;
  }
  const Eigen::Vector3d k = M.colPivHouseholderQr().solve(rhs);
  m.k = {k[0], k[1], k[2]};
  return m;
}

}  // namespace starcal::ground
