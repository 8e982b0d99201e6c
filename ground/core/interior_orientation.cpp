#include "starcal/ground/core/interior_orientation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include <Eigen/Dense>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "starcal/ground/core/geometry.hpp"

namespace starcal::ground {

namespace {

// Derivatives of the elementary rotations of geometry.hpp.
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

/// The start of the LM fit: φ1 = φ2 = 0 and φ3 the quarter turn about the
/// boresight (0, 90, 180 or 270°) under which the centroids follow the
/// turntable best, with f, x0, y0 from a linear fit under it (the paper's
/// eq. 4 with that rotation). A tracker may be mounted at any of them; LM
/// started at φ3 = 0 from a half turn away runs off, or is refused.
Eigen::VectorXd initial_params(const std::vector<PinholeObservation>& obs) {
  const auto n = static_cast<Eigen::Index>(obs.size());
  double best_ssr = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best;
  for (int quarter = 0; quarter < 4; ++quarter) {
    const double phi3 = quarter * (kPi / 2.0);
    const Eigen::Matrix3d A = rot_z(phi3);
    // x = x0 + f·u, y = y0 + f·v with (u, v) the unit-f pinhole point.
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 3);
    Eigen::VectorXd b(2 * n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto& o = obs[static_cast<std::size_t>(k)];
      const Eigen::Vector3d w = A * turntable_direction(o.azimuth_rad, o.elevation_rad);
      M(2 * k, 0) = 1.0;
      M(2 * k, 2) = -w.x() / w.z();
      M(2 * k + 1, 1) = 1.0;
      M(2 * k + 1, 2) = -w.y() / w.z();
      b[2 * k] = o.x_px;
      b[2 * k + 1] = o.y_px;
    }
    const Eigen::Vector3d c = M.colPivHouseholderQr().solve(b);
    const double ssr = (M * c - b).squaredNorm();
    // A start must explain most of the motion of the centroids. A roll 45°
    // from this quarter turn leaves half the spread unexplained; a mirrored
    // campaign (an azimuth of the wrong sign) fits no rotation: f comes out
    // near 0 and the residual is the whole spread.
    const double spread = (b - M.leftCols(2) * M.leftCols(2).colPivHouseholderQr().solve(b)).squaredNorm();
    if (!(ssr < 0.75 * spread)) continue;
    if (!(c[2] > 0.0) || !std::isfinite(ssr) || !(ssr < best_ssr)) continue;
    best_ssr = ssr;
    best = Eigen::VectorXd(6);
    best << 0.0, 0.0, phi3, c[2], c[0], c[1];
  }
  if (best.size() == 6 && best[2] == 0.0) {
    // Upright: x ≈ x0 + f·tanα/cosβ, y ≈ y0 − f·tanβ fitted per axis, f their mean.
    Eigen::MatrixXd Mx(n, 2), My(n, 2);
    Eigen::VectorXd bx(n), by(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto& o = obs[static_cast<std::size_t>(k)];
      Mx(k, 0) = 1.0;
      Mx(k, 1) = std::tan(o.azimuth_rad) / std::cos(o.elevation_rad);
      My(k, 0) = 1.0;
      My(k, 1) = -std::tan(o.elevation_rad);
      bx[k] = o.x_px;
      by[k] = o.y_px;
    }
    const Eigen::Vector2d cx = Mx.colPivHouseholderQr().solve(bx);
    const Eigen::Vector2d cy = My.colPivHouseholderQr().solve(by);
    const double f0 = 0.5 * (cx[1] + cy[1]);
    if (f0 > 0.0 && std::isfinite(f0) && cx[1] > 0.0 && cy[1] > 0.0) best << 0.0, 0.0, 0.0, f0, cx[0], cy[0];
  }
  if (best.size() != 6) {
    throw std::runtime_error(
        "pinhole fit: the centroids do not move with the turntable as the pinhole model expects (under no quarter "
        "turn about the boresight: x with azimuth, y against elevation at 0 deg); check the columns and the sign "
        "conventions");
  }
  return best;
}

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

double wrap_angle(double a) {
  double w = std::remainder(a, 2.0 * kPi);  // [−π, π]
  if (w <= -kPi) w += 2.0 * kPi;
  return w;
}

PrincipalPointCombinations principal_point_combinations(const PinholeParams& p,
                                                        const Eigen::Matrix<double, 6, 6>& covariance) {
  // Where the turntable's zero direction lands on the detector: the pinhole
  // of the paper's eq. 5 at (α, β) = (0, 0). For φ3 = 0 it is x0 + f·φ2,
  // y0 − f·φ1 to first order; for any φ3 it is what the core determines.
  const auto centre = [](const PinholeParams& q) {
    const Eigen::Vector3d w = rot_z(q[2]) * rot_y(q[1]) * rot_x(q[0]) * Eigen::Vector3d(0.0, 0.0, 1.0);
    return Eigen::Vector2d(-(w.x() / w.z()) * q[3] + q[4], -(w.y() / w.z()) * q[3] + q[5]);
  };
  PrincipalPointCombinations out;
  const Eigen::Vector2d c = centre(p);
  out.x_px = c.x();
  out.y_px = c.y();
  Eigen::Matrix<double, 2, 6> g;
  for (int k = 0; k < 6; ++k) {
    const double h = k < 3 ? 1e-7 : 1e-4 * std::max(1.0, std::abs(p[k]));
    PinholeParams a = p, b = p;
    a[k] += h;
    b[k] -= h;
    g.col(k) = (centre(a) - centre(b)) / (2.0 * h);
  }
  const Eigen::Matrix2d cov = g * covariance * g.transpose();
  out.x_se_px = std::sqrt(std::max(0.0, cov(0, 0)));
  out.y_se_px = std::sqrt(std::max(0.0, cov(1, 1)));
  return out;
}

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
  Eigen::VectorXd x = initial_params(obs);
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
  // The same rotation with every angle in (−π, π]: a start a quarter turn
  // away can leave φ3 several turns out.
  for (int k = 0; k < 3; ++k) x[k] = wrap_angle(x[k]);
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
  const PrincipalPointCombinations pc = principal_point_combinations(p, out.covariance);
  out.x0_plus_f_phi2 = pc.x_px;
  out.x0_plus_f_phi2_se = pc.x_se_px;
  out.y0_minus_f_phi1 = pc.y_px;
  out.y0_minus_f_phi1_se = pc.y_se_px;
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
  throw std::runtime_error(c.source + ": no block of the lattice around (0, 0) holds 3 azimuths x 3 elevations "
                           "for the pinhole fit");
}

}  // namespace starcal::ground
