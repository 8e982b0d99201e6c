// The exact rotations, turntable direction, pinhole and star-vector
// conventions of SPEC §2 (seed eqs. 1, 2, 4, 9, 10, 11-12).
#pragma once

#include <Eigen/Core>

#include "starcal/ground/core/calibration_model.hpp"

namespace starcal::ground {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kArcsecPerRad = 180.0 / kPi * 3600.0;

/// Rx(b) = [[1,0,0],[0,cos b,sin b],[0,-sin b,cos b]] (SPEC §2).
Eigen::Matrix3d rot_x(double b);
/// Ry(a) = [[cos a,0,-sin a],[0,1,0],[sin a,0,cos a]].
Eigen::Matrix3d rot_y(double a);
/// Rz(p) = [[cos p,sin p,0],[-sin p,cos p,0],[0,0,1]] (the seed's misprint fixed).
Eigen::Matrix3d rot_z(double p);

/// A = Rz(phi3) Ry(phi2) Rx(phi1), exact (seed eq. 1).
Eigen::Matrix3d alignment_matrix(const Alignment& a);

/// Star direction in the turntable frame, v = Rx(el) Ry(az) [0,0,1]^T (seed eq. 2), radians.
Eigen::Vector3d turntable_direction(double azimuth_rad, double elevation_rad);

/// Ideal image point of the sensor-frame direction w (seed eq. 4), pixels.
Eigen::Vector2d pinhole_project(const Intrinsics& in, const Eigen::Vector3d& w);

/// Unit star vector of a corrected centroid (seed eq. 10): normalize(-(x-x0), -(y-y0), f).
Eigen::Vector3d star_vector(const Intrinsics& in, double x_corrected, double y_corrected);

/// The angle error of a computed vector against a reference (seed eqs. 11-12,
/// SPEC §2): x = (Lc2 - Lr2)/Lr3, y = (Lc1 - Lr1)/Lr3, radians.
Eigen::Vector2d angle_error(const Eigen::Vector3d& reference, const Eigen::Vector3d& computed);

}  // namespace starcal::ground
