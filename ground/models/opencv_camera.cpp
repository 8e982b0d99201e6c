#include "starcal/ground/models/opencv_camera.hpp"

#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Dense>

#include "starcal/ground/core/residual_field.hpp"

namespace starcal::ground {

namespace {

// OpenCV's computeTiltProjectionMatrix: the projection of a sensor tilted by
// τx (about x) then τy (about y) back onto the untilted image plane.
Eigen::Matrix3d tilt_matrix(double tx, double ty) {
  const double cx = std::cos(tx), sx = std::sin(tx), cy = std::cos(ty), sy = std::sin(ty);
  Eigen::Matrix3d rx, ry;
  rx << 1, 0, 0, 0, cx, sx, 0, -sx, cx;
  ry << cy, 0, -sy, 0, 1, 0, sy, 0, cy;
  const Eigen::Matrix3d rxy = ry * rx;
  Eigen::Matrix3d pz;
  pz << rxy(2, 2), 0, -rxy(0, 2), 0, rxy(2, 2), -rxy(1, 2), 0, 0, 1;
  return pz * rxy;
}

struct Reprojection {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  const std::vector<Eigen::Vector2d>* normalised = nullptr;
  const std::vector<Eigen::Vector2d>* measured = nullptr;
  int ncoef = 14;

  int inputs() const { return 4 + ncoef; }
  int values() const { return static_cast<int>(2 * measured->size()); }

  static OpenCvCamera camera_of(const Eigen::VectorXd& p, int ncoef) {
    OpenCvCamera c;
    c.coefficients = ncoef;
    c.fx = p[0];
    c.fy = p[1];
    c.cx = p[2];
    c.cy = p[3];
    for (int k = 0; k < ncoef; ++k) c.dist[static_cast<std::size_t>(k)] = p[4 + k];
    return c;
  }

  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
    const OpenCvCamera c = camera_of(p, ncoef);
    for (std::size_t i = 0; i < measured->size(); ++i) {
      const Eigen::Vector2d q = opencv_project(c, (*normalised)[i].x(), (*normalised)[i].y()) - (*measured)[i];
      r[static_cast<Eigen::Index>(2 * i)] = q.x();
      r[static_cast<Eigen::Index>(2 * i + 1)] = q.y();
    }
    return 0;
  }
};

}  // namespace

bool is_opencv_model(int coefficients) {
  return std::find(kOpenCvModels.begin(), kOpenCvModels.end(), coefficients) != kOpenCvModels.end();
}

std::string opencv_model_name(int coefficients) { return "opencv" + std::to_string(coefficients); }

Eigen::Vector2d opencv_project(const OpenCvCamera& c, double x, double y) {
  const auto& k = c.dist;
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + k[0] * r2 + k[1] * r4 + k[4] * r6) / (1 + k[5] * r2 + k[6] * r4 + k[7] * r6);
  const double xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x) + k[8] * r2 + k[9] * r4;
  const double yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y + k[10] * r2 + k[11] * r4;
  const Eigen::Vector3d t = tilt_matrix(k[12], k[13]) * Eigen::Vector3d(xd, yd, 1.0);
  const double inv = t.z() != 0.0 ? 1.0 / t.z() : 1.0;
  return {c.fx * inv * t.x() + c.cx, c.fy * inv * t.y() + c.cy};
}

Eigen::Vector2d opencv_undistort(const OpenCvCamera& c, double u, double v, int max_iterations) {
  const auto& k = c.dist;
  const Eigen::Vector3d un = tilt_matrix(k[12], k[13]).inverse() * Eigen::Vector3d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
  const double inv = un.z() != 0.0 ? 1.0 / un.z() : 1.0;
  const double x0 = inv * un.x(), y0 = inv * un.y();
  double x = x0, y = y0;
  for (int j = 0; j < max_iterations; ++j) {
    const double r2 = x * x + y * y;
    const double icdist = (1 + ((k[7] * r2 + k[6]) * r2 + k[5]) * r2) / (1 + ((k[4] * r2 + k[1]) * r2 + k[0]) * r2);
    if (icdist < 0) return {(u - c.cx) / c.fx, (v - c.cy) / c.fy};  // as OpenCV: no inverse there
    const double dx = 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x) + k[8] * r2 + k[9] * r2 * r2;
    const double dy = k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y + k[10] * r2 + k[11] * r2 * r2;
    const double nx = (x0 - dx) * icdist, ny = (y0 - dy) * icdist;
    const bool still = nx == x && ny == y;
    x = nx;
    y = ny;
    if (still) break;
  }
  return {x, y};
}

OpenCvCamera fit_opencv_camera(const std::vector<Eigen::Vector2d>& normalised,
                               const std::vector<Eigen::Vector2d>& centroids_px, const Intrinsics& initial,
                               int coefficients) {
  if (!is_opencv_model(coefficients)) {
    throw std::invalid_argument("OpenCV camera: 5, 8, 12 or 14 coefficients, not " + std::to_string(coefficients));
  }
  if (normalised.size() != centroids_px.size() || normalised.size() < 10) {
    throw std::invalid_argument("OpenCV camera: needs at least 10 nodes, has " + std::to_string(centroids_px.size()));
  }
  Reprojection f;
  f.normalised = &normalised;
  f.measured = &centroids_px;
  f.ncoef = coefficients;
  Eigen::VectorXd p = Eigen::VectorXd::Zero(f.inputs());
  // Our pinhole is x = f·xu + x0 with xu = −w1/w3: OpenCV's fx = f, cx = x0.
  p[0] = p[1] = initial.f_px;
  p[2] = initial.x0_px;
  p[3] = initial.y0_px;
  Eigen::NumericalDiff<Reprojection> nd(f);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Reprojection>> lm(nd);
  lm.parameters.maxfev = 20000;
  lm.parameters.xtol = 1e-14;
  lm.parameters.ftol = 1e-14;
  lm.minimize(p);
  OpenCvCamera c = Reprojection::camera_of(p, coefficients);
  Eigen::VectorXd r(f.values());
  f(p, r);
  c.train_rms_px = std::sqrt(r.squaredNorm() / static_cast<double>(centroids_px.size()));
  c.lm_iterations = static_cast<int>(lm.iter);
  return c;
}

double opencv_max_abs_coefficient(const OpenCvCamera& c) {
  double m = 0.0;
  for (std::size_t k = 0; k < 12; ++k) m = std::max(m, std::abs(c.dist[k]));
  return m;
}

std::string opencv_camera_yaml(const OpenCvCamera& c) {
  char b[128];
  auto num = [&](double v) {
    // Exponent form: every number reads back as a double, to the last bit.
    std::snprintf(b, sizeof b, "%.17e", v);
    return std::string(b);
  };
  std::string o = "%YAML:1.0\n---\n";
  o += "image_width: " + std::to_string(c.image_width) + "\n";
  o += "image_height: " + std::to_string(c.image_height) + "\n";
  o += "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ ";
  const double k[9] = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  for (int i = 0; i < 9; ++i) o += num(k[i]) + (i < 8 ? ", " : " ]\n");
  o += "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: " + std::to_string(c.coefficients) +
       "\n   dt: d\n   data: [ ";
  for (int i = 0; i < c.coefficients; ++i) o += num(c.dist[static_cast<std::size_t>(i)]) + (i + 1 < c.coefficients ? ", " : " ]\n");
  return o;
}

Eigen::Vector2d OpenCvDistortion::correction(double x_px, double y_px) const {
  const Eigen::Vector2d n = opencv_undistort(camera_, x_px, y_px);
  return {pinhole_.x0_px + pinhole_.f_px * n.x() - x_px, pinhole_.y0_px + pinhole_.f_px * n.y() - y_px};
}

namespace {

std::string opencv_description(int coefficients) {
  const char* terms = coefficients == 5    ? "radial k1 k2 k3 + tangential p1 p2"
                      : coefficients == 8  ? "rational radial k1..k6 + tangential"
                      : coefficients == 12 ? "rational + tangential + thin prism s1..s4"
                                           : "rational + tangential + thin prism + tilted sensor";
  return "OpenCV camera model, " + std::to_string(coefficients) + " coefficients (" + terms +
         "), fitted to the averaged nodes by Levenberg-Marquardt; undistorted as cv::undistortPoints does";
}

}  // namespace

OpenCvFitter::OpenCvFitter(int image_width, int image_height, int coefficients)
    : width_(image_width), height_(image_height), coefficients_(coefficients) {
  if (!is_opencv_model(coefficients)) {
    throw std::invalid_argument("OpenCV camera: 5, 8, 12 or 14 coefficients, not " + std::to_string(coefficients));
  }
  name_ = opencv_model_name(coefficients);
  description_ = opencv_description(coefficients);
}

std::unique_ptr<DistortionModel> OpenCvFitter::fit(const ResidualField& field) const {
  std::vector<Eigen::Vector2d> normalised, centroids;
  const Intrinsics& in = field.intrinsics;
  for (const auto& n : field.nodes) {
    if (!n.present) continue;
    normalised.emplace_back((n.ideal_x_px - in.x0_px) / in.f_px, (n.ideal_y_px - in.y0_px) / in.f_px);
    centroids.emplace_back(n.x_px, n.y_px);
  }
  OpenCvCamera c = fit_opencv_camera(normalised, centroids, in, coefficients_);
  c.image_width = width_;
  c.image_height = height_;
  return std::make_unique<OpenCvDistortion>(std::move(c), in);
}

}  // namespace starcal::ground
