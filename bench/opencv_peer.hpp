// The peer a user would otherwise pick: OpenCV's camera model and
// cv::undistortPoints, with its 5- and 14-coefficient distortion models FITTED
// BY OUR GROUND CODE to the same simulated turntable campaign (issue 5 (a)).
//
// OpenCV's model maps an undistorted normalised point (xu, yu) = (X/Z, Y/Z) to
// a distorted one and then to pixels u = fx·xd + cx, v = fy·yd + cy.
// For a turntable node we know the direction w in the sensor frame from OUR
// fitted alignment (seed eq. 1); in SPEC §2's pinhole (x = -(w1/w3)·f + x0)
// the matching normalised point is (xu, yu) = (-w1/w3, -w2/w3). The fit is a
// Levenberg–Marquardt (Eigen's unsupported module, forward-difference
// Jacobian) of fx, fy, cx, cy and the distortion coefficients on the averaged
// node centroids, with cv::projectPoints as the forward model (so the model is
// exactly the one cv::undistortPoints inverts). The alignment stays ours: a
// user of OpenCV with our turntable would get the same.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

#include "starcal/ground/core/calibration_model.hpp"

namespace starcal::bench {

struct OpenCvModel {
  int coefficients = 5;  ///< 5 (k1 k2 p1 p2 k3) or 14 (+ k4 k5 k6 s1..s4 τx τy)
  cv::Mat camera;        ///< 3×3 CV_64F
  cv::Mat dist;          ///< 1×coefficients CV_64F
  double train_rms_px = 0.0;
  int lm_iterations = 0;
};

/// Fits the model to (sensor-frame direction, measured centroid) pairs.
OpenCvModel fit_opencv_model(const std::vector<Eigen::Vector3d>& directions_sensor,
                             const std::vector<Eigen::Vector2d>& centroids_px,
                             const ground::Intrinsics& initial, int coefficients);

/// Unit star vector in the sensor frame of one centroid through
/// cv::undistortPoints (default criteria), SPEC §2 sign convention.
Eigen::Vector3d opencv_star_vector(const OpenCvModel& m, double x_px, double y_px);

}  // namespace starcal::bench
