// The radial distortion baseline: its correction's symmetry, and its fit on
// residual fields that are exactly radial.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "starcal/ground/models/radial_model.hpp"

namespace {

using namespace starcal::ground;

RadialModel random_model(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RadialModel m;
  m.centre_x = 512.0 + 20.0 * u(rng);
  m.centre_y = 512.0 + 20.0 * u(rng);
  m.inv_scale = 1.0 / 600.0;
  m.k = {3.0 * u(rng), 1.0 * u(rng), 0.3 * u(rng)};
  return m;
}

/// A 9 x 9 residual field over the detector whose Δ is `truth` exactly.
ResidualField radial_field(const RadialModel& truth) {
  ResidualField f;
  f.intrinsics = {2900.0, 510.0, 515.0};
  f.n_az = 9;
  f.n_el = 9;
  for (int ia = 0; ia < 9; ++ia) {
    for (int ie = 0; ie < 9; ++ie) {
      NodeResidual n;
      n.ia = ia;
      n.ie = ie;
      n.present = true;
      n.x_px = 40.0 + 118.0 * ia;
      n.y_px = 45.0 + 117.0 * ie;
      const Eigen::Vector2d d = radial_correction(truth, n.x_px, n.y_px);
      n.dx_px = d.x();
      n.dy_px = d.y();
      n.ideal_x_px = n.x_px + d.x();
      n.ideal_y_px = n.y_px + d.y();
      f.nodes.push_back(n);
    }
  }
  return f;
}

TEST(RadialModel, CorrectionIsRadialAndOddAboutItsCentre) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-500.0, 500.0);
  for (int trial = 0; trial < 200; ++trial) {
    const RadialModel m = random_model(rng);
    const double ux = u(rng), uy = u(rng);
    const Eigen::Vector2d a = radial_correction(m, m.centre_x + ux, m.centre_y + uy);
    const Eigen::Vector2d b = radial_correction(m, m.centre_x - ux, m.centre_y - uy);
    EXPECT_NEAR(a.x(), -b.x(), 1e-9 * (1.0 + std::abs(a.x())));
    EXPECT_NEAR(a.y(), -b.y(), 1e-9 * (1.0 + std::abs(a.y())));
    // Along the offset from the centre: no tangential part.
    EXPECT_NEAR(a.x() * uy - a.y() * ux, 0.0, 1e-9 * (1.0 + a.norm() * std::hypot(ux, uy)));
  }
  const RadialModel m = random_model(rng);
  const Eigen::Vector2d c = radial_correction(m, m.centre_x, m.centre_y);
  EXPECT_EQ(c.x(), 0.0);
  EXPECT_EQ(c.y(), 0.0);
}

TEST(RadialModel, FitReproducesAnExactlyRadialField) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const RadialModel truth = random_model(rng);
    const ResidualField f = radial_field(truth);
    const RadialModel fit = fit_radial(f);
    double worst = 0.0;
    for (const auto& n : f.nodes) {
      const Eigen::Vector2d d = radial_correction(fit, n.x_px, n.y_px);
      worst = std::max(worst, std::hypot(d.x() - n.dx_px, d.y() - n.dy_px));
    }
    EXPECT_LT(worst, 1e-3) << "trial " << trial << ": worst node residual " << worst << " px";
  }
}

TEST(RadialModel, ModelInterfaceReportsTheFittedCorrection) {
  std::mt19937 rng(17);
  const RadialModel truth = random_model(rng);
  const ResidualField f = radial_field(truth);
  const RadialFitter fitter;
  EXPECT_EQ(fitter.name(), "radial");
  const auto model = fitter.fit(f);
  ASSERT_NE(model, nullptr);
  EXPECT_EQ(model->name(), "radial");
  const RadialModel direct = fit_radial(f);
  for (double x : {100.0, 500.0, 900.0}) {
    const Eigen::Vector2d a = model->correction(x, 1000.0 - x);
    const Eigen::Vector2d b = radial_correction(direct, x, 1000.0 - x);
    EXPECT_DOUBLE_EQ(a.x(), b.x());
    EXPECT_DOUBLE_EQ(a.y(), b.y());
  }
}

}  // namespace
