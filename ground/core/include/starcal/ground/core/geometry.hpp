// The exact rotations, turntable direction, pinhole and star-vector
// conventions starcal uses everywhere (the paper's eqs. 1, 2, 4, 9, 10, 11-12).
#pragma once

#include <span>

#include <Eigen/Core>

#include "starcal/ground/core/calibration_model.hpp"

namespace starcal::ground {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kArcsecPerRad = 180.0 / kPi * 3600.0;

/// Rx(b) = [[1,0,0],[0,cos b,sin b],[0,-sin b,cos b]].
Eigen::Matrix3d rot_x(double b);
/// Ry(a) = [[cos a,0,-sin a],[0,1,0],[sin a,0,cos a]].
Eigen::Matrix3d rot_y(double a);
/// Rz(p) = [[cos p,sin p,0],[-sin p,cos p,0],[0,0,1]] (the paper's misprint fixed).
Eigen::Matrix3d rot_z(double p);

/// A = Rz(phi3) Ry(phi2) Rx(phi1), exact (the paper's eq. 1).
Eigen::Matrix3d alignment_matrix(const Alignment& a);

/// Star direction in the turntable frame, v = Rx(el) Ry(az) [0,0,1]^T (the paper's eq. 2), radians.
Eigen::Vector3d turntable_direction(double azimuth_rad, double elevation_rad);

/// Ideal image point of the sensor-frame direction w (the paper's eq. 4), pixels.
Eigen::Vector2d pinhole_project(const Intrinsics& in, const Eigen::Vector3d& w);

/// Unit star vector of a corrected centroid (the paper's eq. 10): normalize(-(x-x0), -(y-y0), f).
Eigen::Vector3d star_vector(const Intrinsics& in, double x_corrected, double y_corrected);

/// The angle error of a computed vector against a reference (the paper's eqs. 11-12):
/// x = (Lc2 - Lr2)/Lr3, y = (Lc1 - Lr1)/Lr3, radians.
Eigen::Vector2d angle_error(const Eigen::Vector3d& reference, const Eigen::Vector3d& computed);

/// The proper rotation R minimising Σ w_k |R·from_k − to_k|² (Wahba's
/// problem, solved by the SVD of B = Σ w_k to_k from_kᵀ: R = U·diag(1, 1,
/// det U·det V)·Vᵀ, Markley 1988). Empty weights mean all ones. The one
/// solver of the fitter (true-frame figures, `evaluate`, `diff`) and of the
/// sky test's attitudes. Throws std::invalid_argument when the counts differ,
/// the sets are empty, or a weight is negative or not finite.
Eigen::Matrix3d best_rotation(std::span<const Eigen::Vector3d> from, std::span<const Eigen::Vector3d> to,
                              std::span<const double> weights = {});

}  // namespace starcal::ground
