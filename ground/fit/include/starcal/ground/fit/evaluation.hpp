// Accuracy evaluation of the paper's §1.3: reference vectors Lr from the fitted
// alignment (eq. 9), computed vectors Lc from corrected centroids (eq. 10),
// angle errors (eqs. 11-12), figures 3·std in arcseconds. Also the
// boundary jump (the paper's §2.1). The best rotation between two vector sets
// is core/geometry.hpp's best_rotation.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/distortion_model.hpp"

namespace starcal::ground {

/// A measured star at a known turntable pose.
struct EvalPoint {
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  double x_px = 0.0;
  double y_px = 0.0;
};

/// Fewer points than this give no 3σ figure: the sample standard deviation
/// of a handful of points says little (and of one point, nothing), so
/// reports print none rather than a number that reads as a result.
inline constexpr std::size_t kMinPointsFor3Sigma = 10;

/// 3σ figures of a set of angle errors.
struct AxisFigures {
  std::size_t points = 0;
  bool has_3sigma() const { return points >= kMinPointsFor3Sigma; }
  double x_3sigma_arcsec = 0.0;
  double y_3sigma_arcsec = 0.0;
  double x_mean_arcsec = 0.0;
  double y_mean_arcsec = 0.0;
  /// The largest |error| of each component: beside every 3σ figure, since
  /// one bad point hides in a 3σ over hundreds.
  double x_max_arcsec = 0.0;
  double y_max_arcsec = 0.0;
};

/// 3·std (sample standard deviation) of each component, radians in, arcsec out.
AxisFigures three_sigma(std::span<const Eigen::Vector2d> errors_rad);

/// Lr of eq. 9 for a turntable pose: the fitted alignment applied to v (unit).
Eigen::Vector3d reference_vector(const Alignment& a, double azimuth_deg, double elevation_deg);

/// The angle errors (radians, (ΔLx, ΔLy)) of `model` on the points.
std::vector<Eigen::Vector2d> angle_errors(const DistortionModel& model, const Intrinsics& in, const Alignment& a,
                                          std::span<const EvalPoint> points);

/// One sample of the boundary jump: a point on an interior edge and the angle
/// between the star vectors computed with either neighbouring cell.
struct JumpSample {
  double x_px = 0.0, y_px = 0.0;
  double jump_arcsec = 0.0;
  int edge = 0;  ///< running edge number, for plots
};

struct BoundaryJump {
  std::size_t edges = 0;
  std::vector<JumpSample> samples;
  double rms_arcsec = 0.0;
  double three_sigma_arcsec = 0.0;  ///< 3·RMS (σ about zero: the jump is 0 for identical cells)
  double max_arcsec = 0.0;
};

/// Samples `per_edge` points strictly inside every edge shared by two enabled cells.
BoundaryJump boundary_jump(const CalibrationModel& model, int per_edge = 10);

}  // namespace starcal::ground
