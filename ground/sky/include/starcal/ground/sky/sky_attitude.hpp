// Attitude from star vectors (Wahba's problem), for the sky test.
//
// Convention: the attitude matrix C maps inertial (catalogue) vectors to the
// sensor frame, b ≈ C r. The attitude error of an estimate is the small
// rotation δ = C_est·C_trueᵀ ≈ I + [θ]× expressed about the SENSOR axes;
// θx (about x, moves stars along y) corresponds to the paper's ΔLx and θy to
// ΔLy (the angle errors of the paper's eqs. 11-12).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <span>

namespace starcal::ground {

/// Optimal C minimising Σ w_i |b_i − C r_i|² by SVD of B = Σ w_i b_i r_iᵀ
/// (Markley 1988): core/geometry.hpp's best_rotation(ref, body, weights),
/// after the checks of an attitude. Needs at least two non-parallel pairs;
/// throws std::invalid_argument otherwise. Empty weights mean all ones.
Eigen::Matrix3d solve_attitude_svd(std::span<const Eigen::Vector3d> body, std::span<const Eigen::Vector3d> ref,
                                   std::span<const double> weights = {});

/// Same problem by Davenport's q-method (largest eigenvector of the 4×4 K
/// matrix); returns the quaternion of C (Eigen's convention: C = q.toRotationMatrix()).
Eigen::Quaterniond solve_attitude_davenport(std::span<const Eigen::Vector3d> body,
                                            std::span<const Eigen::Vector3d> ref,
                                            std::span<const double> weights = {});

/// Rotation angles (radians) about the sensor axes of δ = C_est·C_trueᵀ
/// (exact: the rotation vector of δ).
Eigen::Vector3d attitude_error_sensor_axes(const Eigen::Matrix3d& c_est, const Eigen::Matrix3d& c_true);

}  // namespace starcal::ground
