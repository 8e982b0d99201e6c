#include "opencv_peer.hpp"

#include <opencv2/calib3d.hpp>

#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include <cmath>
#include <stdexcept>

namespace starcal::bench {
namespace {

struct Residual {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  std::vector<cv::Point3d> object;  // (xu, yu, 1)
  std::vector<Eigen::Vector2d> measured;
  int ncoef = 5;
  int n_params = 0;

  int inputs() const { return n_params; }
  int values() const { return static_cast<int>(2 * measured.size()); }

  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
    cv::Mat K = (cv::Mat_<double>(3, 3) << p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1);
    cv::Mat d(1, ncoef, CV_64F);
    for (int k = 0; k < ncoef; ++k) d.at<double>(0, k) = p[4 + k];
    std::vector<cv::Point2d> img;
    cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, d, img);
    for (std::size_t i = 0; i < measured.size(); ++i) {
      r[static_cast<Eigen::Index>(2 * i)] = img[i].x - measured[i].x();
      r[static_cast<Eigen::Index>(2 * i + 1)] = img[i].y - measured[i].y();
    }
    return 0;
  }
};

}  // namespace

OpenCvModel fit_opencv_model(const std::vector<Eigen::Vector3d>& directions_sensor,
                             const std::vector<Eigen::Vector2d>& centroids_px,
                             const ground::Intrinsics& initial, int coefficients) {
  if (coefficients != 5 && coefficients != 14) throw std::invalid_argument("5 or 14 coefficients");
  Residual f;
  f.ncoef = coefficients;
  f.n_params = 4 + coefficients;
  f.measured = centroids_px;
  for (const auto& w : directions_sensor) f.object.emplace_back(-w.x() / w.z(), -w.y() / w.z(), 1.0);

  Eigen::VectorXd p = Eigen::VectorXd::Zero(f.n_params);
  p[0] = p[1] = initial.f_px;
  p[2] = initial.x0_px;
  p[3] = initial.y0_px;
  Eigen::NumericalDiff<Residual> nd(f);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Residual>> lm(nd);
  lm.parameters.maxfev = 20000;
  lm.parameters.xtol = 1e-14;
  lm.parameters.ftol = 1e-14;
  lm.minimize(p);

  OpenCvModel m;
  m.coefficients = coefficients;
  m.camera = (cv::Mat_<double>(3, 3) << p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1);
  m.dist = cv::Mat(1, coefficients, CV_64F);
  for (int k = 0; k < coefficients; ++k) m.dist.at<double>(0, k) = p[4 + k];
  Eigen::VectorXd r(f.values());
  f(p, r);
  m.train_rms_px = std::sqrt(r.squaredNorm() / static_cast<double>(centroids_px.size()));
  m.lm_iterations = static_cast<int>(lm.iter);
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
