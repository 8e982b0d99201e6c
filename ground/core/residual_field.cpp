#include "starcal/ground/core/residual_field.hpp"

#include <algorithm>

#include "starcal/ground/core/geometry.hpp"

namespace starcal::ground {

std::size_t ResidualField::present_count() const {
  return static_cast<std::size_t>(std::count_if(nodes.begin(), nodes.end(), [](const NodeResidual& n) { return n.present; }));
}

ResidualField compute_residual_field(const Campaign& c, const Intrinsics& in, const Alignment& a) {
  ResidualField field;
  field.intrinsics = in;
  field.alignment = a;
  field.n_az = c.n_az();
  field.n_el = c.n_el();
  const Eigen::Matrix3d A = alignment_matrix(a);
  field.nodes.reserve(c.nodes.size());
  for (const auto& n : c.nodes) {
    NodeResidual r;
    r.ia = n.ia;
    r.ie = n.ie;
    r.azimuth_deg = n.azimuth_deg;
    r.elevation_deg = n.elevation_deg;
    r.present = n.present;
    const Eigen::Vector2d ideal =
        pinhole_project(in, A * turntable_direction(n.azimuth_deg * kDegToRad, n.elevation_deg * kDegToRad));
    r.ideal_x_px = ideal.x();
    r.ideal_y_px = ideal.y();
    if (n.present) {
      r.x_px = n.x_px;
      r.y_px = n.y_px;
      r.dx_px = ideal.x() - n.x_px;  // eq. 5
      r.dy_px = ideal.y() - n.y_px;
    }
    field.nodes.push_back(r);
  }
  return field;
}

}  // namespace starcal::ground
