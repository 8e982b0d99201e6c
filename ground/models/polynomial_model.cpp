#include "starcal/ground/models/polynomial_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

namespace starcal::ground {

std::array<double, 9> polynomial_monomials(double xn, double yn) {
  return {xn, yn, xn * xn, xn * yn, yn * yn, xn * xn * xn, xn * xn * yn, xn * yn * yn, yn * yn * yn};
}

Eigen::Vector2d polynomial_correction(const PolynomialModel& p, double x, double y) {
  const double xn = (x - p.centre_x) * p.inv_scale;
  const double yn = (y - p.centre_y) * p.inv_scale;
  const auto m = polynomial_monomials(xn, yn);
  double dx = 0.0, dy = 0.0;
  for (std::size_t k = 0; k < 9; ++k) {
    dx += p.rx[k] * m[k];
    dy += p.ry[k] * m[k];
  }
  return {dx, dy};
}

PolynomialModel fit_polynomial_in(const ResidualField& field, const PolynomialModel& normalisation) {
  PolynomialModel p = normalisation;
  std::vector<const NodeResidual*> used;
  for (const auto& n : field.nodes) {
    if (n.present) used.push_back(&n);
  }
  if (used.size() < 9) throw std::runtime_error("polynomial fit: fewer than 9 nodes");
  Eigen::MatrixXd M(static_cast<Eigen::Index>(used.size()), 9);
  Eigen::MatrixXd rhs(M.rows(), 2);
  for (std::size_t k = 0; k < used.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    const auto m = polynomial_monomials((used[k]->x_px - p.centre_x) * p.inv_scale, (used[k]->y_px - p.centre_y) * p.inv_scale);
    for (int c = 0; c < 9; ++c) M(i, c) = m[static_cast<std::size_t>(c)];
    rhs(i, 0) = used[k]->dx_px;
    rhs(i, 1) = used[k]->dy_px;
  }
  const Eigen::MatrixXd sol = M.colPivHouseholderQr().solve(rhs);
  for (std::size_t c = 0; c < 9; ++c) {
    p.rx[c] = sol(static_cast<Eigen::Index>(c), 0);
    p.ry[c] = sol(static_cast<Eigen::Index>(c), 1);
  }
  return p;
}

PolynomialModel fit_polynomial(const ResidualField& field) {
  PolynomialModel p;
  p.centre_x = field.intrinsics.x0_px;
  p.centre_y = field.intrinsics.y0_px;
  double rmax = 0.0;
  std::size_t present = 0;
  for (const auto& n : field.nodes) {
    if (!n.present) continue;
    ++present;
    rmax = std::max(rmax, std::hypot(n.x_px - p.centre_x, n.y_px - p.centre_y));
  }
  if (present < 9 || !(rmax > 0.0)) throw std::runtime_error("polynomial fit: fewer than 9 nodes");
  p.inv_scale = 1.0 / rmax;
  return fit_polynomial_in(field, p);
}

Eigen::Vector2d PolynomialDistortion::correction(double x, double y) const { return polynomial_correction(model_, x, y); }

std::string_view PolynomialFitter::description() const { return "global 3rd-order polynomial (eq. 7)"; }
std::unique_ptr<DistortionModel> PolynomialFitter::fit(const ResidualField& f) const {
  return std::make_unique<PolynomialDistortion>(fit_polynomial(f));
}

}  // namespace starcal::ground
