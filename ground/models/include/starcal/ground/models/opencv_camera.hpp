// OpenCV's camera model, fitted on the ground without linking OpenCV, for
// users whose other tools read an OpenCV camera file.
//
// The model (OpenCV's projectPoints / undistortPoints, "rational + thin
// prism + tilted sensor", 14 coefficients k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4
// τx τy; the 5-coefficient model is its first five): an undistorted
// normalised point (xu, yu) is distorted to (xd, yd), then
// u = fx·xd + cx, v = fy·yd + cy (pixels).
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

struct OpenCvCamera {
  int coefficients = 14;          ///< 5 or 14 (the rest of dist stays 0)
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
/// starting from the pinhole `initial`. Throws std::invalid_argument for a
/// count other than 5 or 14, or fewer than 10 points.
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

/// The 14-coefficient model as one of the compared models ("opencv14"): the
/// correction that moves a centroid to where this project's pinhole (f, x0,
/// y0 of the fit) puts the undistorted direction.
class OpenCvDistortion final : public DistortionModel {
 public:
  OpenCvDistortion(OpenCvCamera camera, Intrinsics pinhole) : camera_(std::move(camera)), pinhole_(pinhole) {}
  std::string_view name() const override { return "opencv14"; }
  Eigen::Vector2d correction(double x_px, double y_px) const override;
  const OpenCvCamera& camera() const { return camera_; }

 private:
  OpenCvCamera camera_;
  Intrinsics pinhole_;
};

/// Fits OpenCvDistortion to the present nodes of a field (the averaged node
/// centroids and their ideal directions). Not registered by default: `fit`
/// adds it for --export-opencv. Cross-validates with 10 folds (an LM fit per fold).
class OpenCvFitter final : public ModelFitter {
 public:
  OpenCvFitter(int image_width, int image_height) : width_(image_width), height_(image_height) {}
  std::string_view name() const override { return "opencv14"; }
  std::string_view description() const override;
  std::unique_ptr<DistortionModel> fit(const ResidualField& field) const override;
  int cross_validation_folds() const override { return 10; }

 private:
  int width_, height_;
};

}  // namespace starcal::ground
