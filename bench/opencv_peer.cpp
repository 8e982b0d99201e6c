#include "opencv_peer.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <stdexcept>

#include "starcal/ground/models/opencv_camera.hpp"

namespace starcal::bench {

// The fit is the ground fitter's (ground/opencv_camera.hpp): one piece of
// code serves `fit --export-opencv` and this comparison.
OpenCvModel fit_opencv_model(const std::vector<Eigen::Vector3d>& directions_sensor,
                             const std::vector<Eigen::Vector2d>& centroids_px,
                             const ground::Intrinsics& initial, int coefficients) {
  std::vector<Eigen::Vector2d> normalised;
  for (const auto& w : directions_sensor) normalised.emplace_back(-w.x() / w.z(), -w.y() / w.z());
  const ground::OpenCvCamera c = ground::fit_opencv_camera(normalised, centroids_px, initial, coefficients);
  OpenCvModel m;
  m.coefficients = coefficients;
  m.camera = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  m.dist = cv::Mat(1, coefficients, CV_64F);
  for (int k = 0; k < coefficients; ++k) m.dist.at<double>(0, k) = c.dist[static_cast<std::size_t>(k)];
  m.train_rms_px = c.train_rms_px;
  m.lm_iterations = c.lm_iterations;
  return m;
}

Eigen::Vector3d opencv_star_vector(const OpenCvModel& m, double x_px, double y_px) {
  cv::Mat src(1, 1, CV_64FC2), dst;
  src.at<cv::Vec2d>(0, 0) = cv::Vec2d(x_px, y_px);
  cv::undistortPoints(src, dst, m.camera, m.dist);
  const cv::Vec2d u = dst.at<cv::Vec2d>(0, 0);
  // (xu, yu) = (-w1/w3, -w2/w3): w ∝ (-xu, -yu, 1).
  return Eigen::Vector3d(-u[0], -u[1], 1.0).normalized();
}

}  // namespace starcal::bench
