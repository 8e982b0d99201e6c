// The paper's figures that the fitter must reproduce on the default simulated sensor (validation set, not training).
#include <gtest/gtest.h>

#include <cmath>

#include "support/paper_fixture.hpp"
#include <Eigen/Geometry>

#include "starcal/ground/core/geometry.hpp"

namespace {

using namespace starcal::ground;
using starcal::test::paper_case;
using starcal::test::faults_case;

TEST(PaperFigures, RankingAndZoneNearTable1) {
  const CalibrationFit& fit = paper_case().fit;
  ASSERT_EQ(fit.validation_kind, "validation_set");
  const auto* r = fit.method("radial");
  const auto* p = fit.method("polynomial");
  const auto* z = fit.method("zone");
  ASSERT_TRUE(r && p && z);
  EXPECT_EQ(z->validation.points, 200u);
  // radial > polynomial > zone on each axis.
  EXPECT_GT(r->validation.x_3sigma_arcsec, p->validation.x_3sigma_arcsec);
  EXPECT_GT(r->validation.y_3sigma_arcsec, p->validation.y_3sigma_arcsec);
  EXPECT_GT(p->validation.x_3sigma_arcsec, z->validation.x_3sigma_arcsec);
  EXPECT_GT(p->validation.y_3sigma_arcsec, z->validation.y_3sigma_arcsec);
  // Zone at least 20 % better than the polynomial on each axis.
  EXPECT_LE(z->validation.x_3sigma_arcsec, 0.8 * p->validation.x_3sigma_arcsec);
  EXPECT_LE(z->validation.y_3sigma_arcsec, 0.8 * p->validation.y_3sigma_arcsec);
  // Within about 10 % of the paper's 7.3 / 8.6".
  EXPECT_NEAR(z->validation.x_3sigma_arcsec, 7.3, 0.73);
  EXPECT_NEAR(z->validation.y_3sigma_arcsec, 8.6, 0.86);
  // The zone term reproduces the nodes: training residual zero by construction.
  EXPECT_LT(z->train.x_3sigma_arcsec, 1e-6);
  EXPECT_LT(z->train.y_3sigma_arcsec, 1e-6);
  // Attitude estimate: validation / sqrt(18).
  EXPECT_NEAR(fit.attitude_x_3sigma_arcsec, z->validation.x_3sigma_arcsec / std::sqrt(18.0), 1e-12);
}

TEST(PaperFigures, BoundaryJumpSameOrderAsPaper) {
  const CalibrationFit& fit = paper_case().fit;
  EXPECT_EQ(fit.jump.edges, 2u * 9u * 8u);
  EXPECT_GT(fit.jump.three_sigma_arcsec, 0.01);
  EXPECT_LT(fit.jump.three_sigma_arcsec, 0.5);
}

TEST(PaperFigures, RightInTheTrueSensorFrame) {
  const auto& pc = paper_case();
  const CalibrationFit& fit = pc.fit;
  const DistortionModel* zone = fit.fitted("zone");
  ASSERT_NE(zone, nullptr);
  std::vector<Eigen::Vector3d> computed, truth;
  for (std::size_t k = 0; k < fit.validation_points.size(); ++k) {
    const auto& p = fit.validation_points[k];
    const Eigen::Vector2d d = zone->correction(p.x_px, p.y_px);
    computed.push_back(star_vector(fit.interior.intrinsics, p.x_px + d.x(), p.y_px + d.y()));
    truth.push_back(pc.sim.validation_true_direction[k]);
  }
  const Eigen::Matrix3d R = best_rotation(computed, truth);
  std::vector<Eigen::Vector2d> err;
  for (std::size_t k = 0; k < computed.size(); ++k) err.push_back(angle_error(truth[k], R * computed[k]));
  const AxisFigures f = three_sigma(err);
  const auto* z = fit.method("zone");
  EXPECT_NEAR(f.x_3sigma_arcsec, z->validation.x_3sigma_arcsec, 0.5);
  EXPECT_NEAR(f.y_3sigma_arcsec, z->validation.y_3sigma_arcsec, 0.5);
  // And the best rotation is nearly the identity: the fitted frame is the sensor's up to the pp trade-off.
  EXPECT_LT(Eigen::AngleAxisd(R).angle(), 0.01);
}

TEST(PaperFigures, FaultsAreAbsorbed) {
  const CalibrationFit& clean = paper_case().fit;
  const CalibrationFit& faulty = faults_case().fit;
  EXPECT_EQ(faulty.campaign.rejected.size(), 3u);
  EXPECT_EQ(faulty.mesh_build.synthesized_nodes.size(), 2u);
  int flagged = 0;
  for (auto f : faulty.model.mesh.cell_flags) flagged += (f & kCellSynthesizedCorner) != 0;
  EXPECT_EQ(flagged, 4 + 2);  // an interior node touches 4 cells, a rim node 2
  for (const char* name : {"radial", "polynomial", "zone"}) {
    const auto* a = clean.method(name);
    const auto* b = faulty.method(name);
    EXPECT_NEAR(b->validation.x_3sigma_arcsec, a->validation.x_3sigma_arcsec, 0.05 * a->validation.x_3sigma_arcsec) << name;
    EXPECT_NEAR(b->validation.y_3sigma_arcsec, a->validation.y_3sigma_arcsec, 0.05 * a->validation.y_3sigma_arcsec) << name;
  }
}

}  // namespace
