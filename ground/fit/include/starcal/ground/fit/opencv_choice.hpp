// Which OpenCV camera model `fit --export-opencv` writes: with --opencv-model
// N that one (the only one fitted); by default the one with the fewest
// coefficients whose held-out figure is within kOpenCvChoiceTolerance of the
// best candidate's, since more coefficients that do not predict the held-out
// points better only follow the nodes (and a rational or thin-prism model
// on a star tracker's small distortion is often degenerate).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/models/opencv_camera.hpp"

namespace starcal::ground {

/// "Within 10 % of the best": held-out figure <= (1 + this) * the best's.
inline constexpr double kOpenCvChoiceTolerance = 0.10;

struct OpenCvCandidate {
  int coefficients = 0;
  const MethodResult* method = nullptr;  ///< its figures (methods.opencvN)
  const OpenCvDistortion* model = nullptr;
  /// What the candidates are ranked by (arcsec): x + y 3σ on the held-out
  /// points (validation set or cross-validation); with fewer than 10 held-out
  /// points, x + y of the largest |error| instead.
  double held_out_arcsec = 0.0;
  bool within_tolerance = false;
};

struct OpenCvChoice {
  std::vector<OpenCvCandidate> candidates;  ///< every OpenCV model fitted, fewest coefficients first
  std::size_t chosen_index = 0;             ///< into candidates (when there are any)
  bool by_3sigma = true;                    ///< false: ranked by the largest errors (too few points)
  /// The model written; null when no OpenCV model was fitted.
  const OpenCvCandidate* chosen() const { return candidates.empty() ? nullptr : &candidates[chosen_index]; }
};

/// The candidates of `fit` (its methods opencv5 ... opencv14) and the choice.
/// The candidates point into `fit`: keep it.
OpenCvChoice choose_opencv_model(const CalibrationFit& fit);

/// The report's `opencv_camera` section for the chosen model, with
/// `candidates`; null when no OpenCV model was fitted.
nlohmann::json opencv_camera_report(const CalibrationFit& fit, const std::string& path);

/// Lines for the summary of `fit`: the choice with each candidate's 3σ and
/// max, and a warning when the chosen camera is degenerate; empty without.
std::string opencv_summary_text(const CalibrationFit& fit);

}  // namespace starcal::ground
