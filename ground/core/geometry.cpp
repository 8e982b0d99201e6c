#include "starcal/ground/core/geometry.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>
#include <Eigen/SVD>

namespace starcal::ground {

Eigen::Matrix3d rot_x(double b) {
  const double c = std::cos(b), s = std::sin(b);
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, c, s, 0, -s, c;
  return m;
}

Eigen::Matrix3d rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << c, 0, -s, 0, 1, 0, s, 0, c;
  return m;
}

Eigen::Matrix3d rot_z(double p) {
  const double c = std::cos(p), s = std::sin(p);
  Eigen::Matrix3d m;
  m << c, s, 0, -s, c, 0, 0, 0, 1;
  return m;
}

Eigen::Matrix3d alignment_matrix(const Alignment& a) {
  return rot_z(a.phi3) * rot_y(a.phi2) * rot_x(a.phi1);
}

Eigen::Vector3d turntable_direction(double az, double el) {
  return {-std::sin(az), std::cos(az) * std::sin(el), std::cos(az) * std::cos(el)};
}

Eigen::Vector2d pinhole_project(const Intrinsics& in, const Eigen::Vector3d& w) {
  return {-(w.x() / w.z()) * in.f_px + in.x0_px, -(w.y() / w.z()) * in.f_px + in.y0_px};
}

Eigen::Vector3d star_vector(const Intrinsics& in, double x, double y) {
  return Eigen::Vector3d(-(x - in.x0_px), -(y - in.y0_px), in.f_px).normalized();
}

Eigen::Vector2d angle_error(const Eigen::Vector3d& r, const Eigen::Vector3d& c) {
  return {(c.y() - r.y()) / r.z(), (c.x() - r.x()) / r.z()};
}

Eigen::Matrix3d best_rotation(std::span<const Eigen::Vector3d> from, std::span<const Eigen::Vector3d> to,
                              std::span<const double> weights) {
  if (from.size() != to.size() || from.empty()) throw std::invalid_argument("best_rotation: sizes differ or empty");
  if (!weights.empty() && weights.size() != from.size()) throw std::invalid_argument("best_rotation: weight count differs");
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < from.size(); ++k) {
    const double w = weights.empty() ? 1.0 : weights[k];
    if (!(w >= 0.0) || !std::isfinite(w)) throw std::invalid_argument("best_rotation: a weight is negative or not finite");
    B += w * to[k] * from[k].transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  const Eigen::Vector3d d(1.0, 1.0, U.determinant() * V.determinant());
  return U * d.asDiagonal() * V.transpose();
}

}  // namespace starcal::ground
