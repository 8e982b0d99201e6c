// OpenCV's camera model, fitted on the ground without linking OpenCV, for
// users whose other tools read an OpenCV camera file.
//
// The model (OpenCV's projectPoints / undistortPoints, "rational + thin
// prism + tilted sensor", 14 coefficients k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4
// τx τy): an undistorted normalised point (xu, yu) is distorted to (xd, yd),
// then u = fx·xd + cx, v = fy·yd + cy (pixels). OpenCV's smaller models are
// its first 5 (radial k1 k2 k3, tangential p1 p2), 8 (+ the rational
// denominator k4 k5 k6) and 12 (+ the thin prism s1..s4) coefficients, the
// rest zero, exactly as a distortion vector of that length means to OpenCV.
//
// Sign convention: in this project's pinhole, x = −(w1/w3)·f + x0 (see
// docs/conventions.md), so a direction w of the sensor frame has the
// normalised point (xu, yu) = (−w1/w3, −w2/w3); the star vector of an
// undistorted point is normalize(−xu, −yu, 1). The turntable alignment stays
// the one the fitter solved.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/distortion_model.hpp"

namespace starcal::ground {

/// OpenCV's distortion models by their number of coefficients.
inline constexpr std::array<int, 4> kOpenCvModels{5, 8, 12, 14};
bool is_opencv_model(int coefficients);
/// The model's name among the compared models: "opencv5" ... "opencv14".
std::string opencv_model_name(int coefficients);

struct OpenCvCamera {
  int coefficients = 14;          ///< 5, 8, 12 or 14 (the rest of dist stays 0)
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  std::array<double, 14> dist{};  ///< k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 τx τy
  int image_width = 0, image_height = 0;
  double train_rms_px = 0.0;      ///< RMS of the reprojection residual at the fitted nodes
  int lm_iterations = 0;
};

/// Pixel position of the normalised point (xu, yu) (OpenCV's projectPoints).
Eigen::Vector2d opencv_project(const OpenCvCamera& c, double xu, double yu);

/// Normalised point of a pixel (OpenCV's undistortPoints iteration: untilt,
/// then x = (x0 − δ(x))·icdist(x)), run until it stops moving (at most
/// `max_iterations`). OpenCV's default of 5 iterations agrees with it to far
/// below 1e-6 px for a star tracker's small distortion.
Eigen::Vector2d opencv_undistort(const OpenCvCamera& c, double u, double v, int max_iterations = 100);

/// Fits fx, fy, cx, cy and the coefficients (Eigen Levenberg–Marquardt,
/// forward differences) to pairs of normalised points and measured centroids,
/// starting from the pinhole `initial` (every coefficient 0). Throws
/// std::invalid_argument for a count not in kOpenCvModels, or fewer than 10 points.
OpenCvCamera fit_opencv_camera(const std::vector<Eigen::Vector2d>& normalised,
                               const std::vector<Eigen::Vector2d>& centroids_px, const Intrinsics& initial,
                               int coefficients = 14);

/// The largest |k1..k6, s1..s4, p1, p2| of the camera; above
/// kOpenCvDegenerateCoefficient the fit is degenerate: it reproduces the
/// nodes, but coefficients that cancel each other follow nothing between them.
double opencv_max_abs_coefficient(const OpenCvCamera& c);
inline constexpr double kOpenCvDegenerateCoefficient = 100.0;

/// The camera as an OpenCV FileStorage YAML file (cv::FileStorage reads it):
/// camera_matrix (3×3) and distortion_coefficients (1×N) as !!opencv-matrix,
/// image_width, image_height.
std::string opencv_camera_yaml(const OpenCvCamera& c);

/// An OpenCV camera as one of the compared models ("opencv5" ... "opencv14",
/// by its coefficients): the correction that moves a centroid to where this
/// project's pinhole (f, x0, y0 of the fit) puts the undistorted direction.
class OpenCvDistortion final : public DistortionModel {
 public:
  OpenCvDistortion(OpenCvCamera camera, Intrinsics pinhole)
      : camera_(std::move(camera)), pinhole_(pinhole), name_(opencv_model_name(camera_.coefficients)) {}
  std::string_view name() const override { return name_; }
  Eigen::Vector2d correction(double x_px, double y_px) const override;
  const OpenCvCamera& camera() const { return camera_; }

 private:
  OpenCvCamera camera_;
  Intrinsics pinhole_;
  std::string name_;
};

/// Fits OpenCvDistortion with `coefficients` coefficients (kOpenCvModels) to
/// the present nodes of a field (the averaged node centroids and their ideal
/// directions). Not registered by default: `fit` adds them for
/// --export-opencv. Cross-validates with 10 folds (an LM fit per fold).
class OpenCvFitter final : public ModelFitter {
 public:
  /// Throws std::invalid_argument for a count not in kOpenCvModels.
  OpenCvFitter(int image_width, int image_height, int coefficients = 14);
  std::string_view name() const override { return name_; }
  std::string_view description() const override { return description_; }
  std::unique_ptr<DistortionModel> fit(const ResidualField& field) const override;
  int cross_validation_folds() const override { return 10; }

 private:
  int width_, height_, coefficients_;
  std::string name_, description_;
};

}  // namespace starcal::ground
