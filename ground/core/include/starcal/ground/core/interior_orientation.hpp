// Alignment and interior orientation (the paper's §1.1, eqs. 1-6): φ1, φ2, φ3, f, x0,
// y0 by Levenberg-Marquardt on the core nodes, with the analytic Jacobian.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/campaign.hpp"

namespace starcal::ground {

/// One averaged node used by the pinhole fit.
struct PinholeObservation {
  double azimuth_rad = 0.0;
  double elevation_rad = 0.0;
  double x_px = 0.0;
  double y_px = 0.0;
};

/// Parameter vector order of the paper's eq. 6: (φ1, φ2, φ3, f, x0, y0).
using PinholeParams = Eigen::Matrix<double, 6, 1>;
PinholeParams pack_params(const Alignment& a, const Intrinsics& in);
void unpack_params(const PinholeParams& p, Alignment& a, Intrinsics& in);

/// An angle wrapped to (−π, π].
double wrap_angle(double a);

/// The well-determined pair over a small core (the principal point trades
/// against a rotation): the pixel where the turntable's zero direction
/// (α, β) = (0, 0) lands, x0 − f·w1/w3, y0 − f·w2/w3 with w = A·(0, 0, 1).
/// For φ3 = 0 these are x0 + f·φ2 and y0 − f·φ1 to first order; they hold
/// for any φ3. Standard errors by the covariance (numerical gradient).
struct PrincipalPointCombinations {
  double x_px = 0.0, x_se_px = 0.0;
  double y_px = 0.0, y_se_px = 0.0;
};
PrincipalPointCombinations principal_point_combinations(const PinholeParams& p,
                                                        const Eigen::Matrix<double, 6, 6>& covariance);

/// P of the paper's eq. 5: (ideal − actual) for each observation, interleaved x, y.
Eigen::VectorXd pinhole_residuals(const PinholeParams& p, const std::vector<PinholeObservation>& obs);
/// J of the paper's eq. 6, analytic: 2·n × 6.
Eigen::MatrixXd pinhole_jacobian(const PinholeParams& p, const std::vector<PinholeObservation>& obs);

struct InteriorOrientationFit {
  Intrinsics intrinsics;
  Alignment alignment;
  bool converged = false;
  int lm_status = 0;  ///< Eigen::LevenbergMarquardtSpace::Status
  std::string lm_status_text;
  int iterations = 0;
  double rms_px = 0.0;   ///< per-coordinate RMS residual on the core nodes
  double sigma_px = 0.0; ///< sqrt(SSR / (2n − 6)), the σ of the covariance
  /// Standard errors, order (φ1, φ2, φ3, f, x0, y0): σ²(JᵀJ)⁻¹.
  std::array<double, 6> standard_error{};
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> correlation = Eigen::Matrix<double, 6, 6>::Zero();
  /// The well-determined combinations (the principal point trades against
  /// a rotation over a small core): x0 + f·φ2 and y0 − f·φ1, with their σ.
  double x0_plus_f_phi2 = 0.0, x0_plus_f_phi2_se = 0.0;
  double y0_minus_f_phi1 = 0.0, y0_minus_f_phi1_se = 0.0;
  std::size_t observations = 0;
};

/// LM with the analytic Jacobian, started from a linear fit of the
/// observations under the quarter turn about the boresight (φ3 = 0, 90, 180
/// or 270°) that fits them best; the angles are returned in (−π, π]. Throws std::runtime_error when there are fewer than 5
/// observations or the start is inconsistent with the conventions of geometry.hpp.
InteriorOrientationFit fit_interior_orientation(const std::vector<PinholeObservation>& obs);

/// Which nodes form the core.
struct CoreSelection {
  double requested_half_deg = 3.0;
  double used_half_deg = 3.0;
  bool widened = false;
  int distinct_az = 0, distinct_el = 0;
  std::vector<int> node_indices;  ///< into Campaign::nodes
};

/// Present nodes with |az|, |el| ≤ half; when that holds fewer than 3 distinct
/// azimuths, 3 distinct elevations or 9 nodes, widened to the smallest block
/// that does. Throws when even the whole lattice does not.
CoreSelection select_core(const Campaign& c, double core_half_deg);

}  // namespace starcal::ground
