// The OpenCV camera model of the ground fitter against OpenCV itself: the
// forward model against cv::projectPoints, the undistortion against
// cv::undistortPoints, and a fitted camera file read by cv::FileStorage and
// used by cv::undistortPoints reproduces the fitter's own evaluation.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/models/opencv_camera.hpp"
#include "starcal/ground/sim/simulator.hpp"

namespace {

namespace g = starcal::ground;

cv::Mat camera_matrix(const g::OpenCvCamera& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}
cv::Mat dist_row(const g::OpenCvCamera& c) {
  cv::Mat d(1, c.coefficients, CV_64F);
  for (int k = 0; k < c.coefficients; ++k) d.at<double>(0, k) = c.dist[static_cast<std::size_t>(k)];
  return d;
}

// A star-tracker-like camera with every coefficient of its model non-zero
// (OpenCV's models: the first 5, 8, 12 or 14 coefficients; the rest 0).
g::OpenCvCamera random_camera(std::mt19937_64& rng, int coefficients = 14) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  g::OpenCvCamera c;
  c.coefficients = coefficients;
  c.fx = 5000 + 20 * u(rng);
  c.fy = c.fx * (1 + 1e-4 * u(rng));
  c.cx = 511.5 + 3 * u(rng);
  c.cy = 511.5 + 3 * u(rng);
  const double scale[14] = {0.3, 2.0, 1e-3, 1e-3, 5.0, 0.1, 1.0, 3.0, 1e-3, 1e-2, 1e-3, 1e-2, 2e-3, 2e-3};
  for (int k = 0; k < coefficients; ++k) c.dist[static_cast<std::size_t>(k)] = scale[k] * u(rng);
  return c;
}

// Every model, and OpenCV told the model by the length of its distortion vector.
class EveryModel : public ::testing::TestWithParam<int> {};
INSTANTIATE_TEST_SUITE_P(OpenCvCamera, EveryModel, ::testing::ValuesIn(g::kOpenCvModels),
                         [](const auto& info) { return "k" + std::to_string(info.param); });

TEST_P(EveryModel, ForwardModelIsProjectPoints) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 0.1);  // ±5.7°: beyond a 20° field's corners
  for (int trial = 0; trial < 20; ++trial) {
    const g::OpenCvCamera c = random_camera(rng, GetParam());
    std::vector<cv::Point3d> obj;
    for (int k = 0; k < 50; ++k) obj.emplace_back(u(rng), u(rng), 1.0);
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(c), dist_row(c), img);
    for (std::size_t k = 0; k < obj.size(); ++k) {
      const Eigen::Vector2d p = g::opencv_project(c, obj[k].x, obj[k].y);
      EXPECT_NEAR(p.x(), img[k].x, 1e-8) << trial << " " << k;
      EXPECT_NEAR(p.y(), img[k].y, 1e-8) << trial << " " << k;
    }
  }
}

TEST_P(EveryModel, UndistortionIsUndistortPoints) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-0.5, 1023.5);
  for (int trial = 0; trial < 20; ++trial) {
    const g::OpenCvCamera c = random_camera(rng, GetParam());
    cv::Mat src(1, 50, CV_64FC2), dst;
    for (int k = 0; k < 50; ++k) src.at<cv::Vec2d>(0, k) = cv::Vec2d(u(rng), u(rng));
    cv::undistortPoints(src, dst, camera_matrix(c), dist_row(c));  // OpenCV's default: 5 iterations
    for (int k = 0; k < 50; ++k) {
      const cv::Vec2d s = src.at<cv::Vec2d>(0, k), d = dst.at<cv::Vec2d>(0, k);
      const Eigen::Vector2d n = g::opencv_undistort(c, s[0], s[1]);
      EXPECT_NEAR(n.x() * c.fx, d[0] * c.fx, 1e-6) << trial << " " << k;  // pixels
      EXPECT_NEAR(n.y() * c.fy, d[1] * c.fy, 1e-6) << trial << " " << k;
    }
  }
}

TEST_P(EveryModel, ExportedFileReproducesTheFittersEvaluation) {
  const int n = GetParam();
  const std::string name = g::opencv_model_name(n);
  g::SimulationConfig cfg = g::preset_config("paper");
  cfg.lattice = 8;
  cfg.frames = 3;
  cfg.validation_points = 40;
  const g::SimulatedCampaign sim = g::simulate(g::preset_sensor("paper"), cfg);
  std::vector<std::size_t> lines(sim.campaign.size());
  for (std::size_t k = 0; k < lines.size(); ++k) lines[k] = k + 2;
  const g::Campaign campaign = g::build_campaign(sim.campaign, lines, "sim");
  std::vector<g::TurntablePoint> validation;
  for (const auto& r : sim.validation) validation.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
  g::FitOptions opt;
  opt.methods = {"zone"};
  opt.opencv_models = {n};
  const g::CalibrationFit fit = g::fit_calibration(campaign, &validation, opt);
  const auto* model = dynamic_cast<const g::OpenCvDistortion*>(fit.fitted(name));
  ASSERT_NE(model, nullptr);
  ASSERT_NE(fit.method(name), nullptr);
  EXPECT_EQ(model->camera().coefficients, n);
  for (std::size_t k = static_cast<std::size_t>(n); k < 14; ++k) EXPECT_EQ(model->camera().dist[k], 0.0) << k;
  EXPECT_LT(fit.method(name)->validation.x_3sigma_arcsec, 60.0);

  const auto path =
      std::filesystem::temp_directory_path() / ("starcal-opencv-" + std::to_string(::getpid()) + "-" + name + ".yml");
  std::ofstream(path) << g::opencv_camera_yaml(model->camera());
  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  const int width = static_cast<int>(fs["image_width"]), height = static_cast<int>(fs["image_height"]);
  fs.release();
  std::filesystem::remove(path);
  EXPECT_EQ(width, 1024);
  EXPECT_EQ(height, 1024);
  ASSERT_EQ(K.rows, 3);
  ASSERT_EQ(D.cols, n);
  const auto& c = model->camera();
  EXPECT_EQ(K.at<double>(0, 0), c.fx);  // the text holds every bit
  EXPECT_EQ(K.at<double>(1, 2), c.cy);
  for (int k = 0; k < n; ++k) EXPECT_EQ(D.at<double>(0, k), c.dist[static_cast<std::size_t>(k)]) << k;

  // cv::undistortPoints with the file, mapped through this project's pinhole
  // (x′ = x0 + f·xu), against the fitter's own correction of each point.
  const g::Intrinsics& in = fit.interior.intrinsics;
  cv::Mat src(1, static_cast<int>(validation.size()), CV_64FC2), dst;
  for (std::size_t k = 0; k < validation.size(); ++k) {
    src.at<cv::Vec2d>(0, static_cast<int>(k)) = cv::Vec2d(validation[k].x_px, validation[k].y_px);
  }
  // Iterated to convergence as the fitter's evaluation is: OpenCV's default
  // 5 iterations fall short by microns of a pixel for a fitted rational
  // model whose coefficients nearly cancel (a degenerate fit).
  cv::undistortPoints(src, dst, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT, 100, 0.0));
  double worst = 0.0;
  for (std::size_t k = 0; k < validation.size(); ++k) {
    const cv::Vec2d n = dst.at<cv::Vec2d>(0, static_cast<int>(k));
    const Eigen::Vector2d ours = model->correction(validation[k].x_px, validation[k].y_px);
    const double dx = in.x0_px + in.f_px * n[0] - validation[k].x_px;
    const double dy = in.y0_px + in.f_px * n[1] - validation[k].y_px;
    worst = std::max({worst, std::abs(dx - ours.x()), std::abs(dy - ours.y())});
  }
  EXPECT_LT(worst, 1e-6) << "px";
}

}  // namespace
