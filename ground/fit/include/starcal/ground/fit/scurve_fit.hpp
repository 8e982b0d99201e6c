// Pixel-phase (S-curve) compensation beyond the paper: the correction
// common::ScurveModel estimated from a sub-pixel turntable scan, then removed
// from every campaign node before the polynomial and zone fits.
//
// The zone-division paper (Zone-division calibration of star trackers, 2017)
// names in its conclusion the error its method leaves: the centroider's bias
// against the star's sub-pixel position. It repeats every pixel, so nodes
// degrees apart cannot follow it. A scan can: over one pixel the optics'
// distortion is affine, so at each scan site
//   ideal − measured = (affine trend of the site) + c(measured phase, rho2)
// with the ideal point from the campaign's alignment and interior orientation
// (the paper's eq. 6 model). Per axis, a linear least-squares fit of
//   - a shape of the MEASURED phase: a ramp in the centred phase m − round(m)
//     (the centre-of-gravity bias is close to a sawtooth whose jump lies where
//     the window's centre pixel changes, inside the measured-phase gap around
//     1/2 where no star is ever measured) plus a few sine/cosine harmonics;
//     with field dependence the same again times rho2 (the PSF widens off
//     axis). Ramp and harmonics have zero mean: no constant trades against
//     the site offsets;
//   - an affine trend per site: its offset fitted, its gradient from the
//     campaign's zone model at the site (a free gradient would trade against
//     the ramp at a site that does not cross the half pixel);
// rho2 is measured about a centre fitted to the scan (variable projection:
// for a trial centre the rest is linear; Levenberg–Marquardt moves the
// centre), since the PSF widens about the true optical axis and the 6° core
// misplaces the principal point by tens of pixels; the fitted centre is kept
// when it lowers the held-out scan figure and lies on the detector, else the
// principal point is the centre;
// then the shape tabulated into ScurveModel's periodic table (a node on the
// half pixel takes the middle of the jump; the fewest bins that reproduce the
// shape at every scan position to 0.001 px rms), and rounds of (remove the S-curve
// from the nodes → refit the alignment and interior orientation on the core →
// refit the S-curve) until the correction changes by less than 1e-4 px. The
// number of harmonics is chosen by held-out scan data (k-fold over strips of
// measured phase: the shape must predict the bias between the phases it was
// fitted on), never by the validation set.
#pragma once

#include <span>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "starcal/common/scurve_model.hpp"
#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/core/scurve_scan.hpp"

namespace starcal::ground {

struct ScurveFitOptions {
  /// Harmonics of the shape (beside its ramp), chosen by the held-out figure.
  std::vector<int> harmonic_candidates{1, 2, 3, 4, 6};
  /// Table sizes, ascending: the first whose tabulation reproduces the fitted
  /// shape at the scan positions to max_tabulation_rms_px (else the last).
  std::vector<int> bin_candidates{8, 12, 16, 24, 32, 48, 64};
  double max_tabulation_rms_px = 0.001;
  int folds = 4;  ///< held-out strips of measured phase: one in `folds` per fold
  int max_rounds = 5;
  double convergence_px = 1e-4;
  /// A site must span this much of a pixel (ideal positions) on each axis:
  /// the S-curve repeats every pixel, a shorter scan sees part of it only.
  double min_span_px = 0.75;
  int min_positions = 36;  ///< averaged positions per site
  /// The shape's change with rho2 is fitted only when the sites' rho2 spread
  /// by at least this (else slope = 0: one shape for the whole field).
  double min_rho2_spread = 0.1;
  /// A scan whose residuals stay above this after the fit is not an affine
  /// trend plus an S-curve (another sensor, a moving turntable): refused.
  double max_residual_rms_px = 0.2;
  /// Fit the centre of the field dependence (kept only when the held-out
  /// figure improves on the principal point's); false: the principal point.
  bool fit_centre = true;
};

/// The centre of the field dependence: the principal point of the core fit,
/// or fitted to the scan (variable projection, Levenberg–Marquardt) when the
/// held-out scan figure says it predicts better.
struct ScurveCentreFigures {
  bool fitted = false;                ///< the model's centre is the fitted one
  std::string reason;                 ///< why fitted or not
  double x_px = 0.0, y_px = 0.0;      ///< the centre used (the model's)
  double principal_x_px = 0.0, principal_y_px = 0.0;
  bool candidates_evaluated = false;  ///< the figures below are set
  double fitted_x_px = 0.0, fitted_y_px = 0.0;
  double fitted_se_x_px = 0.0, fitted_se_y_px = 0.0;  ///< formal standard errors
  double held_out_rms_principal_px = 0.0, held_out_rms_fitted_px = 0.0;  ///< both axes pooled
};

struct ScurveSiteFigures {
  double azimuth_deg = 0.0, elevation_deg = 0.0;
  double x_px = 0.0, y_px = 0.0;  ///< mean measured centroid
  double rho2 = 0.0;
  std::size_t positions = 0;
  std::size_t first_line = 0;
  double span_x_px = 0.0, span_y_px = 0.0;  ///< extent of the ideal positions
  /// Half the peak-to-peak of the fitted correction over the site's positions.
  double amplitude_x_px = 0.0, amplitude_y_px = 0.0;
  double residual_rms_x_px = 0.0, residual_rms_y_px = 0.0;  ///< after trend + S-curve
  /// RMS over the site's positions of the fitted correction's standard error.
  double correction_se_x_px = 0.0, correction_se_y_px = 0.0;
};

struct ScurveCandidate {
  int harmonics = 0;
  double held_out_rms_px = 0.0;  ///< both axes pooled
};

struct ScurveFit {
  common::ScurveModel model;
  bool field_dependence = false;  ///< slope on rho2 fitted
  int harmonics = 0;  ///< of the fitted shape (chosen)
  double tabulation_rms_px = 0.0;  ///< table against the fitted shape at the scan positions
  int folds = 0;
  std::vector<ScurveCandidate> candidates;
  double held_out_rms_px = 0.0;  ///< of the chosen shape size and centre
  ScurveCentreFigures centre;
  double residual_rms_x_px = 0.0, residual_rms_y_px = 0.0;
  /// Standard errors (px, px per rho2) of the table values, bins used.
  std::vector<double> se_x_base, se_x_slope, se_y_base, se_y_slope;
  std::vector<ScurveSiteFigures> sites;
  /// common::scurve_phase_slope of the model on the detector (px/px): what
  /// the runtimes bound at load (common::kScurveMaxPhaseSlope).
  double phase_slope_px_per_px = 0.0;
  int rounds = 0;
  double last_change_px = 0.0;
  std::size_t positions = 0;
  /// The core fit of the last round (S-curve removed from the nodes).
  Intrinsics intrinsics;
  Alignment alignment;
};

/// The campaign with the S-curve removed from every node (robust means).
Campaign scurve_corrected(const Campaign& campaign, const common::ScurveModel& model);
/// The same for turntable points (validation set).
std::vector<TurntablePoint> scurve_corrected(const std::vector<TurntablePoint>& points, const common::ScurveModel& model);

/// Fits the S-curve. Errors ("SCAN:LINE: reason", nothing to write): a scan
/// position off the detector, a site off the detector by the campaign's
/// calibration, a site spanning less than min_span_px on an axis or with
/// fewer than min_positions positions, a singular fit, residuals that are
/// not an S-curve.
ScurveFit fit_scurve(const Campaign& campaign, const Scan& scan, const FitOptions& fit_options,
                     const ScurveFitOptions& options = {});

/// The whole compensation: the S-curve, the paper's pipeline again on the
/// corrected nodes (and corrected validation points), and the zone figures
/// on them as the method "zone_scurve".
struct ScurveCompensation {
  ScurveFit scurve;
  CalibrationFit corrected;  ///< polynomial + zone on S-curve-corrected nodes
  MethodResult zone_scurve;
};

/// Validation 3 sigma against known TRUE directions (sensor frame), the best
/// rotation between fitted and true frame removed: the zone model of `fit`
/// applied to the measured centroids, after the S-curve when given. For
/// simulations (the paper's metric uses the fitted alignment instead).
AxisFigures true_frame_figures(const CalibrationFit& fit, std::span<const TurntableRow> measured,
                               std::span<const Eigen::Vector3d> true_direction,
                               const common::ScurveModel* scurve = nullptr);

/// Why the S-curve must not go into the table, or nothing: a scan from
/// another sensor (or turntable) can pass every check of the scan itself and
/// still make the held-out figures worse. The S-curve is kept only when the
/// zone model's held-out figure (validation set, or the nodes' leave-one-out
/// cross-validation), x + y 3 sigma, is lower with it than without it
/// (`plain`: the paper's fit of the same campaign and validation). Without
/// 3-sigma figures (fewer than 10 points) there is nothing to compare:
/// nothing is returned.
std::optional<std::string> scurve_rejection(const CalibrationFit& plain, const ScurveCompensation& compensation);
/// Why the S-curve must not go into the table because no runtime would load
/// it, or nothing: its phase slope above common::kScurveMaxPhaseSlope (the
/// one limit the runtimes check at load).
std::optional<std::string> scurve_phase_slope_rejection(const ScurveFit& fit);
/// The same rule for any model's held-out figures without and with the
/// S-curve (`model`: "zone model", "temperature model" in the sentence).
std::optional<std::string> scurve_rejection(const AxisFigures& without, const AxisFigures& with,
                                            std::string_view validation_kind, std::string_view model);

ScurveCompensation compensate_scurve(const Campaign& campaign, const Scan& scan,
                                     const std::vector<TurntablePoint>* validation, const FitOptions& fit_options,
                                     const ScurveFitOptions& options = {});

}  // namespace starcal::ground
