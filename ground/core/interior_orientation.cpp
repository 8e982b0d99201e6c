#include "starcal/ground/core/interior_orientation.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include <Eigen/Dense>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "starcal/ground/core/geometry.hpp"

namespace starcal::ground {

namespace {

// Derivatives of the elementary rotations of SPEC §2.
Eigen::Matrix3d d_rot_x(double b) {
  const double c = std::cos(b), s = std::sin(b);
  Eigen::Matrix3d m;
  m << 0, 0, 0, 0, -s, c, 0, -c, -s;
  return m;
}
Eigen::Matrix3d d_rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << -s, 0, -c, 0, 0, 0, c, 0, -s;
  return m;
}
Eigen::Matrix3d d_rot_z(double p) {
  const double c = std::cos(p), s = std::sin(p);
  Eigen::Matrix3d m;
  m << -s, c, 0, -c, -s, 0, 0, 0, 0;
  return m;
}

struct PinholeFunctor : Eigen::DenseFunctor<double> {
  const std::vector<PinholeObservation>* obs;
  explicit PinholeFunctor(const std::vector<PinholeObservation>& o)
      : Eigen::DenseFunctor<double>(6, static_cast<int>(2 * o.size())), obs(&o) {}
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& fvec) const {
    fvec = pinhole_residuals(x, *obs);
    return 0;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& fjac) const {
    fjac = pinhole_jacobian(x, *obs);
    return 0;
  }
};

const char* status_text(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case NotStarted: return "not started";
    case Running: return "running";
    case ImproperInputParameters: return "improper input parameters";
    case RelativeReductionTooSmall: return "relative reduction below ftol";
    case RelativeErrorTooSmall: return "relative step below xtol";
    case RelativeErrorAndReductionTooSmall: return "relative reduction and step below tolerance";
    case CosinusTooSmall: return "gradient orthogonal to residuals (gtol)";
    case TooManyFunctionEvaluation: return "too many function evaluations";
    case FtolTooSmall: return "converged at machine precision (ftol)";
    case XtolTooSmall: return "converged at machine precision (xtol)";
    case GtolTooSmall: return "converged at machine precision (gtol)";
    case UserAsked: return "stopped by user";
  }
  return "unknown";
}

}  // namespace

PinholeParams pack_params(const Alignment& a, const Intrinsics& in) {
  PinholeParams p;
  p << a.phi1, a.phi2, a.phi3, in.f_px, in.x0_px, in.y0_px;
  return p;
}

void unpack_params(const PinholeParams& p, Alignment& a, Intrinsics& in) {
  a = {p[0], p[1], p[2]};
  in = {p[3], p[4], p[5]};
}

Eigen::VectorXd pinhole_residuals(const PinholeParams& p, const std::vector<PinholeObservation>& obs) {
  const Eigen::Matrix3d A = rot_z(p[2]) * rot_y(p[1]) * rot_x(p[0]);
  Eigen::VectorXd r(2 * static_cast<Eigen::Index>(obs.size()));
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const Eigen::Vector3d w = A * turntable_direction(obs[k].azimuth_rad, obs[k].elevation_rad);
    const auto i = static_cast<Eigen::Index>(2 * k);
    r[i] = -(w.x() / w.z()) * p[3] + p[4] - obs[k].x_px;      // eq. 5, x
    r[i + 1] = -(w.y() / w.z()) * p[3] + p[5] - obs[k].y_px;  // eq. 5, y
  }
  return r;
}

Eigen::MatrixXd pinhole_jacobian(const PinholeParams& p, const std::vector<PinholeObservation>& obs) {
  const Eigen::Matrix3d Rx = rot_x(p[0]), Ry = rot_y(p[1]), Rz = rot_z(p[2]);
  const std::array<Eigen::Matrix3d, 3> dA{Rz * Ry * d_rot_x(p[0]), Rz * d_rot_y(p[1]) * Rx, d_rot_z(p[2]) * Ry * Rx};
  const Eigen::Matrix3d A = Rz * Ry * Rx;
  const double f = p[3];
  Eigen::MatrixXd J(2 * static_cast<Eigen::Index>(obs.size()), 6);
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const Eigen::Vector3d v = turntable_direction(obs[k].azimuth_rad, obs[k].elevation_rad);
    const Eigen::Vector3d w = A * v;
    const auto i = static_cast<Eigen::Index>(2 * k);
    for (int q = 0; q < 3; ++q) {
      const Eigen::Vector3d dw = dA[static_cast<std::size_t>(q)] * v;
      // d(-w1/w3 · f)/dφ = -f·(dw1·w3 − w1·dw3)/w3²
      J(i, q) = -f * (dw.x() * w.z() - w.x() * dw.z()) / (w.z() * w.z());
      J(i + 1, q) = -f * (dw.y() * w.z() - w.y() * dw.z()) / (w.z() * w.z());
    }
    J(i, 3) = -w.x() / w.z();
    J(i + 1, 3) = -w.y() / w.z();
    J(i, 4) = 1.0;
    J(i + 1, 4) = 0.0;
    J(i, 5) = 0.0;
    J(i + 1, 5) = 1.0;
  }
  return J;
}

InteriorOrientationFit fit_interior_orientation(const std::vector<PinholeObservation>& obs) {
  if (obs.size() < 5) throw std::runtime_error("pinhole fit: fewer than 5 nodes for 6 parameters");
  // Start: x ≈ x0 + f·tanα/cosβ, y ≈ y0 − f·tanβ (eq. 4 with φ = 0), linear.
  Eigen::MatrixXd M(static_cast<Eigen::Index>(obs.size()), 2);
  Eigen::VectorXd bx(M.rows()), by(M.rows());
  Eigen::MatrixXd N(M.rows(), 2);
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    M(i, 0) = 1.0;
    M(i, 1) = std::tan(obs[k].azimuth_rad) / std::cos(obs[k].elevation_rad);
    N(i, 0) = 1.0;
    N(i, 1) = -std::tan(obs[k].elevation_rad);
    bx[i] = obs[k].x_px;
    by[i] = obs[k].y_px;
  }
  const Eigen::Vector2d cx = M.colPivHouseholderQr().solve(bx);
  const Eigen::Vector2d cy = N.colPivHouseholderQr().solve(by);
  const double f0 = 0.5 * (cx[1] + cy[1]);
  if (!(f0 > 0.0) || !std::isfinite(f0) || cx[1] <= 0.0 || cy[1] <= 0.0) {
    throw std::runtime_error(
        "pinhole fit: the centroids do not move with the turntable as SPEC §2 expects (x with azimuth, "
        "y against elevation); check the columns and the sign conventions");
  }
  Eigen::VectorXd x(6);
  x << 0.0, 0.0, 0.0, f0, cx[0], cy[0];
  PinholeFunctor functor(obs);
  Eigen::LevenbergMarquardt<PinholeFunctor> lm(functor);
  lm.setXtol(1e-15);
  lm.setFtol(1e-15);
  lm.setGtol(0.0);
  lm.setMaxfev(2000);
  const auto status = lm.minimize(x);
  InteriorOrientationFit out;
  out.lm_status = static_cast<int>(status);
  out.lm_status_text = status_text(status);
  out.iterations = static_cast<int>(lm.iterations());
  using namespace Eigen::LevenbergMarquardtSpace;
  const bool status_ok = status == RelativeReductionTooSmall || status == RelativeErrorTooSmall ||
                         status == RelativeErrorAndReductionTooSmall || status == CosinusTooSmall ||
                         status == FtolTooSmall || status == XtolTooSmall || status == GtolTooSmall;
  const PinholeParams p = x;
  unpack_params(p, out.alignment, out.intrinsics);
  const Eigen::VectorXd r = pinhole_residuals(p, obs);
  const Eigen::MatrixXd J = pinhole_jacobian(p, obs);
  out.observations = obs.size();
  out.rms_px = std::sqrt(r.squaredNorm() / static_cast<double>(r.size()));
  const double dof = static_cast<double>(r.size()) - 6.0;
  out.sigma_px = std::sqrt(r.squaredNorm() / dof);
  const Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
  out.covariance = out.sigma_px * out.sigma_px * JtJ.inverse();
  for (int a = 0; a < 6; ++a) out.standard_error[static_cast<std::size_t>(a)] = std::sqrt(std::max(0.0, out.covariance(a, a)));
  for (int a = 0; a < 6; ++a) {
    for (int b = 0; b < 6; ++b) {
      const double d = out.standard_error[static_cast<std::size_t>(a)] * out.standard_error[static_cast<std::size_t>(b)];
      out.correlation(a, b) = d > 0.0 ? out.covariance(a, b) / d : (a == b ? 1.0 : 0.0);
    }
  }
  // Gradients of the combinations with respect to (φ1, φ2, φ3, f, x0, y0).
  PinholeParams gx, gy;
  gx << 0.0, p[3], 0.0, p[1], 1.0, 0.0;
  gy << -p[3], 0.0, 0.0, -p[0], 0.0, 1.0;
  out.x0_plus_f_phi2 = p[4] + p[3] * p[1];
  out.y0_minus_f_phi1 = p[5] - p[3] * p[0];
  out.x0_plus_f_phi2_se = std::sqrt(std::max(0.0, (gx.transpose() * out.covariance * gx)(0, 0)));
  out.y0_minus_f_phi1_se = std::sqrt(std::max(0.0, (gy.transpose() * out.covariance * gy)(0, 0)));
  out.converged = status_ok && p.allFinite() && std::isfinite(out.rms_px) && p[3] > 0.0;
  return out;
}

CoreSelection select_core(const Campaign& c, double half) {
  CoreSelection sel;
  sel.requested_half_deg = half;
  std::set<double> candidates;
  candidates.insert(half);
  for (const auto& n : c.nodes) {
    if (!n.present) continue;
    const double m = std::max(std::abs(n.azimuth_deg), std::abs(n.elevation_deg));
    if (m > half) candidates.insert(m);
  }
  constexpr double kEps = 1e-9;
  for (double h : candidates) {
    std::set<int> az, el;
    std::vector<int> idx;
    for (std::size_t k = 0; k < c.nodes.size(); ++k) {
      const auto& n = c.nodes[k];
      if (!n.present || std::abs(n.azimuth_deg) > h + kEps || std::abs(n.elevation_deg) > h + kEps) continue;
      az.insert(n.ia);
      el.insert(n.ie);
      idx.push_back(static_cast<int>(k));
    }
    if (az.size() >= 3 && el.size() >= 3 && idx.size() >= 9) {
      sel.used_half_deg = h;
      sel.widened = h > half;
      sel.distinct_az = static_cast<int>(az.size());
      sel.distinct_el = static_cast<int>(el.size());
      sel.node_indices = std::move(idx);
      return sel;
    }
  }
  throw std::runtime_error(c.source + ":0: no block of the lattice around (0, 0) holds 3 azimuths x 3 elevations "
                           "for the pinhole fit");
}

}  // namespace starcal::ground
