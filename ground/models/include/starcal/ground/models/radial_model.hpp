// The radial distortion baseline of seed Table 1: odd radial terms about a
// distortion centre (fitted, starting at the principal point), no linear term
// (the focal length carries that):
//   Δ = (x − cx, y − cy)·(k1 r² + k2 r⁴ + k3 r⁶),  r = |(x − cx, y − cy)|·inv_scale.
#pragma once

#include <array>

#include <Eigen/Core>

#include "starcal/ground/core/residual_field.hpp"

namespace starcal::ground {

struct RadialModel {
  double centre_x = 0.0, centre_y = 0.0, inv_scale = 1.0;
  std::array<double, 3> k{};
};

Eigen::Vector2d radial_correction(const RadialModel& m, double x_px, double y_px);
RadialModel fit_radial(const ResidualField& field);

}  // namespace starcal::ground
