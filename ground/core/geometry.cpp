#include "starcal/ground/core/geometry.hpp"

#include <cmath>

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

}  // namespace starcal::ground
