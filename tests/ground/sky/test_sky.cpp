// Sky-test building blocks: catalogue, attitude solvers, trend, and the sky
// simulation on a distortion-free sensor.
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/sim/simulator.hpp"
#include "starcal/ground/sky/sky_attitude.hpp"
#include "starcal/ground/sky/sky_catalog.hpp"
#include "starcal/ground/sky/sky_session.hpp"
#include "starcal/ground/sky/sky_trend.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

namespace sg = starcal::ground;

TEST(SkyAttitude, RecoversAKnownRotationExactlyFromNoiseFreeVectors) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    q.normalize();
    const Eigen::Matrix3d C = q.toRotationMatrix();
    std::vector<Eigen::Vector3d> ref, body;
    std::vector<double> w;
    const int n = 2 + trial % 15;
    for (int i = 0; i < n; ++i) {
      ref.push_back(Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized());
      body.push_back(C * ref.back());
      w.push_back(0.5 + i);
    }
    const Eigen::Matrix3d Csvd = sg::solve_attitude_svd(body, ref);
    EXPECT_LT((Csvd - C).cwiseAbs().maxCoeff(), 1e-12) << trial;
    const Eigen::Matrix3d Cw = sg::solve_attitude_svd(body, ref, w);
    EXPECT_LT((Cw - C).cwiseAbs().maxCoeff(), 1e-12) << trial;
    const Eigen::Matrix3d Cq = sg::solve_attitude_davenport(body, ref, w).toRotationMatrix();
    EXPECT_LT((Cq - C).cwiseAbs().maxCoeff(), 1e-9) << trial;
    EXPECT_LT(sg::attitude_error_sensor_axes(Csvd, C).norm(), 1e-12);
  }
}

TEST(SkyAttitude, ErrorAxesAreAboutTheSensorAxes) {
  const Eigen::Matrix3d C = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const double a = 5e-5;
  const Eigen::Matrix3d Cest = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix() * C;
  const Eigen::Vector3d e = sg::attitude_error_sensor_axes(Cest, C);
  EXPECT_NEAR(e.x(), a, 1e-15);
  EXPECT_NEAR(e.y(), 0.0, 1e-15);
  EXPECT_NEAR(e.z(), 0.0, 1e-15);
}

TEST(SkyAttitude, RejectsDegenerateInput) {
  std::vector<Eigen::Vector3d> one{Eigen::Vector3d::UnitZ()};
  EXPECT_THROW(sg::solve_attitude_svd(one, one), std::invalid_argument);
  std::vector<Eigen::Vector3d> par{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()};
  EXPECT_THROW(sg::solve_attitude_svd(par, par), std::invalid_argument);
}

TEST(SkyTrend, MovingAverageIsCentredAndTruncatedAtTheEnds) {
  std::vector<double> t, v;
  for (int i = 0; i < 10; ++i) {
    t.push_back(i);
    v.push_back(i * i);
  }
  const auto tr = sg::moving_average_trend(t, v, 2.0);  // ±1 s: 3 samples
  EXPECT_DOUBLE_EQ(tr[0], (0.0 + 1.0) / 2.0);
  EXPECT_DOUBLE_EQ(tr[5], (16.0 + 25.0 + 36.0) / 3.0);
  EXPECT_DOUBLE_EQ(tr[9], (64.0 + 81.0) / 2.0);
  const auto same = sg::moving_average_trend(t, v, 0.0);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_DOUBLE_EQ(same[i], v[i]);
}

TEST(SkyCatalog, MagnitudeLawAndStarCountInTheField) {
  const double fov = sg::rectangular_fov_solid_angle(20.0 * sg::kDegToRad, 20.0 * sg::kDegToRad);
  EXPECT_NEAR(fov, 0.1206, 2e-3);
  const auto sky = sg::synthetic_sky(18.0, fov, 3);
  EXPECT_NEAR(sky.limiting_magnitude, 5.2, 0.2);
  const double expected = 18.0 * 4.0 * sg::kPi / fov;
  EXPECT_NEAR(static_cast<double>(sky.stars.size()), expected, 4.0 * std::sqrt(expected));
  // Count in a 20° × 20° field towards +z, and the bright/faint ratio of the law.
  int in_field = 0, brighter = 0;
  for (const auto& s : sky.stars) {
    EXPECT_NEAR(s.direction.norm(), 1.0, 1e-12);
    EXPECT_LE(s.magnitude, sky.limiting_magnitude);
    if (s.direction.z() > 0 && std::abs(s.direction.x() / s.direction.z()) < std::tan(10 * sg::kDegToRad) &&
        std::abs(s.direction.y() / s.direction.z()) < std::tan(10 * sg::kDegToRad))
      ++in_field;
    if (s.magnitude < sky.limiting_magnitude - 1.0) ++brighter;
  }
  EXPECT_NEAR(in_field, 18, 12);
  EXPECT_NEAR(static_cast<double>(brighter) / sky.stars.size(), std::exp(-1.08), 0.03);
}

TEST(SkyTest, DistortionFreeSensorGivesOnlyNoiseInTheTrend) {
  // The "ideal" sensor with the true pinhole as the model: the attitude error
  // is noise, and the trend of it is about √(frames per window) smaller.
  sg::SensorModel s = sg::preset_sensor("noise_only");
  const auto in = s.intrinsics;
  std::vector<sg::SkyModel> models{{"true_pinhole", [in](double x, double y, Eigen::Vector3d& L) {
                                      L = sg::star_vector(in, x, y);
                                      return true;
                                    }}};
  sg::SkyTestOptions opt;
  opt.frames = 3000;
  opt.magnitude_noise = false;
  const auto r = sg::run_sky_test(s, models, opt);
  EXPECT_NEAR(r.mean_stars_per_frame, 18.0, 9.0);
  EXPECT_GT(r.frames_solved, 2900);
  EXPECT_GT(r.distinct_stars, 25);
  const auto& m = r.models[0];
  // Per frame: one star's angle noise 0.05 px · (1/f) rad, attitude ≈ that/√N.
  const double star_arcsec = s.distortion.noise_px / s.intrinsics.f_px * sg::kArcsecPerRad;
  const double expect_total = 3.0 * star_arcsec / std::sqrt(r.mean_stars_per_frame);
  EXPECT_NEAR(m.total_x_3sigma_arcsec, expect_total, 0.35 * expect_total);
  EXPECT_NEAR(m.total_y_3sigma_arcsec, expect_total, 0.35 * expect_total);
  const double per_window = opt.trend_window_s / opt.period_s;
  EXPECT_LT(m.lsfe_x_arcsec, 2.0 * expect_total / std::sqrt(per_window));
  EXPECT_LT(std::abs(m.mean_x_arcsec), 0.05);
}
