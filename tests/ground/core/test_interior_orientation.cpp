// Alignment and interior orientation (the paper's §1.1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/core/interior_orientation.hpp"
#include "starcal/ground/sim/simulator.hpp"

namespace {

using namespace starcal::ground;

Campaign campaign_of(const SimulatedCampaign& sim) {
  std::vector<std::size_t> lines(sim.campaign.size());
  for (std::size_t k = 0; k < lines.size(); ++k) lines[k] = k + 3;
  return build_campaign(sim.campaign, lines, "sim.csv");
}

std::vector<TurntablePoint> points_of(const SimulatedCampaign& sim) {
  std::vector<TurntablePoint> v;
  for (const auto& r : sim.validation) v.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
  return v;
}

TEST(InteriorOrientation, AnalyticJacobianMatchesNumerical) {
  const SensorModel s = preset_sensor("misaligned");
  std::vector<PinholeObservation> obs;
  for (double az : {-8.0, -3.0, 0.5, 6.0})
    for (double el : {-7.0, -1.0, 4.0, 8.0}) {
      const Eigen::Vector2d p = project_turntable(s, az, el);
      obs.push_back({az * kDegToRad, el * kDegToRad, p.x(), p.y()});
    }
  PinholeParams p;
  p << 0.031, -0.022, 0.11, 2890.0, 530.0, 470.0;
  const Eigen::MatrixXd J = pinhole_jacobian(p, obs);
  for (int q = 0; q < 6; ++q) {
    const double h = q < 3 ? 1e-7 : 1e-4;
    PinholeParams a = p, b = p;
    a[q] += h;
    b[q] -= h;
    const Eigen::VectorXd num = (pinhole_residuals(a, obs) - pinhole_residuals(b, obs)) / (2 * h);
    for (Eigen::Index i = 0; i < J.rows(); ++i) {
      EXPECT_NEAR(J(i, q), num[i], 1e-6 * std::max(1.0, std::abs(num[i]))) << "param " << q << " row " << i;
    }
  }
}

TEST(InteriorOrientation, DistortionFreeNoiseFreeFitsBackExactly) {
  SimulationConfig cfg = preset_config("ideal");
  cfg.frames = 2;
  cfg.validation_points = 50;
  for (const char* preset : {"ideal"}) {
    SensorModel s = preset_sensor(preset);
    s.alignment = {0.0090, -0.0013, 0.0176};
    const SimulatedCampaign sim = simulate(s, cfg);
    const auto val = points_of(sim);
    const CalibrationFit fit = fit_calibration(campaign_of(sim), &val);
    ASSERT_TRUE(fit.interior.converged);
    const auto& in = fit.interior.intrinsics;
    const auto& al = fit.interior.alignment;
    EXPECT_NEAR(in.f_px, s.intrinsics.f_px, 1e-9 * s.intrinsics.f_px);
    EXPECT_NEAR(in.x0_px, s.intrinsics.x0_px, 1e-9 * s.intrinsics.x0_px);
    EXPECT_NEAR(in.y0_px, s.intrinsics.y0_px, 1e-9 * s.intrinsics.y0_px);
    EXPECT_NEAR(al.phi1, s.alignment.phi1, 1e-9 * std::abs(s.alignment.phi1));
    EXPECT_NEAR(al.phi2, s.alignment.phi2, 1e-9 * std::abs(s.alignment.phi2));
    EXPECT_NEAR(al.phi3, s.alignment.phi3, 1e-9 * std::abs(s.alignment.phi3));
    for (const auto& m : fit.methods) {
      EXPECT_LT(m.validation.x_3sigma_arcsec, 1e-5) << m.name;
      EXPECT_LT(m.validation.y_3sigma_arcsec, 1e-5) << m.name;
    }
  }
}

TEST(InteriorOrientation, NoiseOnlyWithinThreeStandardErrors) {
  const SensorModel s = preset_sensor("noise_only");
  int outside = 0;
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    SimulationConfig cfg = preset_config("noise_only");
    cfg.seed = seed;
    cfg.validation_points = 0;
    const Campaign c = campaign_of(simulate(s, cfg));
    const CoreSelection core = select_core(c, 3.0);
    std::vector<PinholeObservation> obs;
    for (int k : core.node_indices) {
      const auto& n = c.nodes[static_cast<std::size_t>(k)];
      obs.push_back({n.azimuth_deg * kDegToRad, n.elevation_deg * kDegToRad, n.x_px, n.y_px});
    }
    const InteriorOrientationFit fit = fit_interior_orientation(obs);
    ASSERT_TRUE(fit.converged);
    const PinholeParams truth = pack_params(s.alignment, s.intrinsics);
    const PinholeParams got = pack_params(fit.alignment, fit.intrinsics);
    for (int q = 0; q < 6; ++q) {
      const double se = fit.standard_error[static_cast<std::size_t>(q)];
      EXPECT_GT(se, 0.0);
      if (std::abs(got[q] - truth[q]) > 3.0 * se) ++outside;
    }
    // The correlations the report warns about are there.
    EXPECT_LT(fit.correlation(4, 1), -0.9);
    EXPECT_GT(fit.correlation(5, 0), 0.9);
    // The pair is where the turntable's zero direction lands (x0 + f·φ2,
    // y0 − f·φ1 to first order).
    const PrincipalPointCombinations pc = principal_point_combinations(truth, fit.covariance);
    EXPECT_NEAR(fit.x0_plus_f_phi2, pc.x_px, 3 * fit.x0_plus_f_phi2_se);
    EXPECT_NEAR(fit.y0_minus_f_phi1, pc.y_px, 3 * fit.y0_minus_f_phi1_se);
  }
  EXPECT_EQ(outside, 0);
}

TEST(InteriorOrientation, CoarseLatticeWidensTheCore) {
  const SensorModel s = preset_sensor("wide30");
  SimulationConfig cfg = preset_config("wide30");
  cfg.validation_points = 0;
  const Campaign c = campaign_of(simulate(s, cfg));
  const CoreSelection core = select_core(c, 3.0);
  EXPECT_TRUE(core.widened);
  EXPECT_GE(core.distinct_az, 3);
  EXPECT_GE(core.distinct_el, 3);
  EXPECT_GT(core.used_half_deg, 3.0);
  EXPECT_LT(core.used_half_deg, 4.5);
  const CoreSelection paper = select_core(campaign_of(simulate(preset_sensor("paper"), preset_config("paper"))), 3.0);
  EXPECT_FALSE(paper.widened);
  EXPECT_EQ(paper.node_indices.size(), 16u);
}

}  // namespace

namespace {

using namespace starcal::ground;

double wrapped_difference(double a, double b) { return wrap_angle(a - b); }

// A tracker may be mounted at any roll about its boresight: upright, a
// quarter turn, a half turn, three quarters, or anything between. The fit
// starts from the nearest quarter turn, returns the angles in (−π, π], and
// the well-determined pair (where the turntable's zero direction lands)
// matches the truth for every roll; the accuracy is the upright one.
TEST(InteriorOrientation, AnyRollAboutTheBoresight) {
  SimulationConfig cfg = preset_config("misaligned");
  cfg.lattice = 7;
  cfg.frames = 2;
  cfg.validation_points = 80;
  cfg.half_field_deg = 5.5;  // the corners stay on the detector at any roll
  double upright_x = 0.0, upright_y = 0.0;
  for (double roll_deg : {0.0, 90.0, 180.0, 270.0, 37.0, -131.0, 222.0}) {
    SensorModel s = preset_sensor("misaligned");
    s.alignment.phi3 += roll_deg * kDegToRad;
    const SimulatedCampaign sim = simulate(s, cfg);
    const auto val = points_of(sim);
    FitOptions opt;
    opt.methods = {"polynomial", "zone"};
    const CalibrationFit fit = fit_calibration(campaign_of(sim), &val, opt);
    ASSERT_TRUE(fit.interior.converged) << roll_deg;
    const auto& io = fit.interior;
    for (double phi : {io.alignment.phi1, io.alignment.phi2, io.alignment.phi3}) {
      EXPECT_GT(phi, -kPi) << roll_deg;
      EXPECT_LE(phi, kPi) << roll_deg;
    }
    EXPECT_NEAR(wrapped_difference(io.alignment.phi3, s.alignment.phi3), 0.0, 5.0 * io.standard_error[2] + 1e-6)
        << roll_deg;
    EXPECT_NEAR(io.intrinsics.f_px, s.intrinsics.f_px, 5.0 * io.standard_error[3] + 0.5) << roll_deg;
    const PrincipalPointCombinations truth =
        principal_point_combinations(pack_params(s.alignment, s.intrinsics), io.covariance);
    // The distortion of the preset moves the core fit by a few tenths of a
    // pixel whatever the roll; the pair is that close for every roll.
    EXPECT_NEAR(io.x0_plus_f_phi2, truth.x_px, 1.0) << roll_deg;
    EXPECT_NEAR(io.y0_minus_f_phi1, truth.y_px, 1.0) << roll_deg;
    EXPECT_LT(io.x0_plus_f_phi2_se, 1.0) << roll_deg;
    EXPECT_LT(io.y0_minus_f_phi1_se, 1.0) << roll_deg;
    const MethodResult* zone = fit.method("zone");
    ASSERT_NE(zone, nullptr);
    std::printf("roll %6.1f deg: phi3 %.6f rad (truth %.6f), x0+f*phi2 %.3f (truth %.3f), zone %.2f / %.2f arcsec\n",
                roll_deg, io.alignment.phi3, wrap_angle(s.alignment.phi3), io.x0_plus_f_phi2, truth.x_px,
                zone->validation.x_3sigma_arcsec, zone->validation.y_3sigma_arcsec);
    if (roll_deg == 0.0) {
      upright_x = zone->validation.x_3sigma_arcsec;
      upright_y = zone->validation.y_3sigma_arcsec;
    }
    // At a quarter turn the zone cells stay square on the detector; between
    // them they are diamonds, which the bilinear cells follow less well.
    const bool quarter = std::fmod(roll_deg, 90.0) == 0.0;
    EXPECT_LT(zone->validation.x_3sigma_arcsec, (quarter ? 1.5 : 3.0) * upright_x + 1.0) << roll_deg;
    EXPECT_LT(zone->validation.y_3sigma_arcsec, (quarter ? 1.5 : 3.0) * upright_y + 1.0) << roll_deg;
  }
}

TEST(InteriorOrientation, WrapAngleIsInTheHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3.0 * kPi / 2.0), -kPi / 2.0, 1e-15);
  EXPECT_NEAR(wrap_angle(-58.1), -58.1 + 18.0 * kPi, 1e-12);
  EXPECT_DOUBLE_EQ(wrap_angle(0.25), 0.25);
}

}  // namespace
