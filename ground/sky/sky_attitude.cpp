// Wahba solvers (see sky_attitude.hpp).
#include "starcal/ground/sky/sky_attitude.hpp"

#include <Eigen/Eigenvalues>

#include <stdexcept>

#include "starcal/ground/core/geometry.hpp"

namespace starcal::ground {
namespace {

Eigen::Matrix3d attitude_profile(std::span<const Eigen::Vector3d> body, std::span<const Eigen::Vector3d> ref,
                                 std::span<const double> w) {
  if (body.size() != ref.size()) throw std::invalid_argument("attitude: body and reference counts differ");
  if (!w.empty() && w.size() != body.size()) throw std::invalid_argument("attitude: weight count differs");
  if (body.size() < 2) throw std::invalid_argument("attitude: at least two star pairs are needed");
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < body.size(); ++i) B += (w.empty() ? 1.0 : w[i]) * body[i] * ref[i].transpose();
  // Two non-parallel references are needed for a unique answer.
  bool independent = false;
  for (std::size_t i = 1; i < ref.size() && !independent; ++i) independent = ref[0].cross(ref[i]).norm() > 1e-9;
  if (!independent) throw std::invalid_argument("attitude: all reference vectors are parallel");
  return B;
}

}  // namespace

Eigen::Matrix3d solve_attitude_svd(std::span<const Eigen::Vector3d> body, std::span<const Eigen::Vector3d> ref,
                                   std::span<const double> weights) {
  attitude_profile(body, ref, weights);  // the sky test's checks: counts, two pairs, not all parallel
  return best_rotation(ref, body, weights);  // C·r ≈ b
}

Eigen::Quaterniond solve_attitude_davenport(std::span<const Eigen::Vector3d> body,
                                            std::span<const Eigen::Vector3d> ref, std::span<const double> weights) {
  const Eigen::Matrix3d B = attitude_profile(body, ref, weights);
  // K = [[S − σI, z], [zᵀ, σ]] with S = B + Bᵀ, σ = tr B, z = (B23−B32, B31−B13, B12−B21),
  // for the quaternion (vector, scalar) of the attitude matrix in Shuster's
  // convention; its C equals Eigen's toRotationMatrix() of the conjugate.
  const Eigen::Matrix3d S = B + B.transpose();
  const double sigma = B.trace();
  const Eigen::Vector3d z(B(1, 2) - B(2, 1), B(2, 0) - B(0, 2), B(0, 1) - B(1, 0));
  Eigen::Matrix4d K;
  K.topLeftCorner<3, 3>() = S - sigma * Eigen::Matrix3d::Identity();
  K.topRightCorner<3, 1>() = z;
  K.bottomLeftCorner<1, 3>() = z.transpose();
  K(3, 3) = sigma;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(K);
  const Eigen::Vector4d q = es.eigenvectors().col(3);  // largest eigenvalue last
  // Shuster's q = (q1, q2, q3, q4) gives C = (q4² − |q|²)I + 2 q qᵀ − 2 q4 [q×],
  // which is Eigen's rotation matrix of the quaternion (w = q4, vec = −q).
  Eigen::Quaterniond out(q(3), -q(0), -q(1), -q(2));
  out.normalize();
  return out;
}

Eigen::Vector3d attitude_error_sensor_axes(const Eigen::Matrix3d& c_est, const Eigen::Matrix3d& c_true) {
  const Eigen::Matrix3d d = c_est * c_true.transpose();
  const Eigen::AngleAxisd aa(d);
  return aa.angle() * aa.axis();
}

}  // namespace starcal::ground
