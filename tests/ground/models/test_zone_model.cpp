// The zone mesh (the paper's eq. 8) and the ground's reference evaluation.
#include <gtest/gtest.h>

#include <cmath>

#include "support/paper_fixture.hpp"
#include "starcal/ground/models/polynomial_model.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace {

using namespace starcal::ground;
using starcal::test::paper_case;

TEST(ZoneModel, ReproducesEveryNodeResidual) {
  const CalibrationFit& fit = paper_case().fit;
  const ZoneMesh& m = fit.model.mesh;
  EXPECT_EQ(m.nx, 10);
  EXPECT_EQ(m.ny, 10);
  int checked = 0;
  for (const auto& n : fit.field.nodes) {
    ASSERT_TRUE(n.present);
    const ZoneCorrection z = zone_correction(fit.model, n.x_px, n.y_px);
    EXPECT_NEAR(z.dx, n.dx_px, 1e-9);
    EXPECT_NEAR(z.dy, n.dy_px, 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 100);
}

TEST(ZoneModel, NodesOrderedAlongXAndY) {
  const ZoneMesh& m = paper_case().fit.model.mesh;
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i + 1 < m.nx; ++i) EXPECT_LT(m.node_x[j * m.nx + i], m.node_x[j * m.nx + i + 1]);
  for (int j = 0; j + 1 < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) EXPECT_LT(m.node_y[j * m.nx + i], m.node_y[(j + 1) * m.nx + i]);
}

TEST(ZoneModel, EveryCellInterpolatesItsCorners) {
  const CalibrationModel& model = paper_case().fit.model;
  const ZoneMesh& m = model.mesh;
  // Each cell's own term at each of its corners equals the neighbours' there (continuity at nodes).
  for (int j = 0; j + 1 < m.ny; ++j)
    for (int i = 0; i + 1 < m.nx; ++i)
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) {
          const std::size_t k = static_cast<std::size_t>((j + dj) * m.nx + i + di);
          const Eigen::Vector2d a = cell_term(m, i, j, m.node_x[k], m.node_y[k]);
          const int oi = std::min(i + di, m.nx - 2), oj = std::min(j + dj, m.ny - 2);
          const Eigen::Vector2d b = cell_term(m, oi, oj, m.node_x[k], m.node_y[k]);
          EXPECT_NEAR((a - b).norm(), 0.0, 1e-9);
        }
}

TEST(ZoneModel, OutsideTheMeshIsFlaggedAndClamped) {
  const CalibrationModel& model = paper_case().fit.model;
  const ZoneCorrection far_left = zone_correction(model, 2.0, 512.0);
  EXPECT_TRUE(far_left.extrapolated);
  EXPECT_EQ(far_left.cell_i, 0);
  const ZoneCorrection corner = zone_correction(model, 1020.0, 1020.0);
  EXPECT_TRUE(corner.extrapolated);
  EXPECT_EQ(corner.cell_i, 8);
  EXPECT_EQ(corner.cell_j, 8);
  EXPECT_TRUE(std::isfinite(corner.dx) && std::isfinite(corner.dy));
  const ZoneCorrection centre = zone_correction(model, 512.0, 530.0);
  EXPECT_FALSE(centre.extrapolated);
}

TEST(ZoneModel, AxisAlignedRectangularMeshHasNoBoundaryJump) {
  // A synthetic field on a perfect rectangular grid: bilinear interpolants agree along edges.
  ResidualField f;
  f.intrinsics = {2896.0, 511.5, 511.5};
  f.n_az = 5;
  f.n_el = 4;
  for (int a = 0; a < 5; ++a)
    for (int e = 0; e < 4; ++e) {
      NodeResidual n;
      n.ia = a;
      n.ie = e;
      n.present = true;
      n.x_px = 100.0 + 200.0 * a;
      n.y_px = 150.0 + 230.0 * e;
      n.ideal_x_px = n.x_px;
      n.ideal_y_px = n.y_px;
      n.dx_px = 0.1 * std::sin(0.01 * n.x_px) + 0.05 * std::cos(0.02 * n.y_px);
      n.dy_px = 0.07 * std::cos(0.013 * n.x_px * 0.5 + 0.004 * n.y_px);
      f.nodes.push_back(n);
    }
  // Too few nodes for the 9-term polynomial: use a zero polynomial directly.
  PolynomialModel poly;
  poly.centre_x = 511.5;
  poly.centre_y = 511.5;
  CalibrationModel model;
  model.intrinsics = f.intrinsics;
  model.polynomial = poly;
  model.mesh = build_zone_mesh(f, poly);
  const BoundaryJump j = boundary_jump(model, 10);
  EXPECT_EQ(j.edges, 3u * 3u + 4u * 2u);
  EXPECT_LT(j.max_arcsec, 1e-9);
  for (const auto& n : f.nodes) {
    const ZoneCorrection z = zone_correction(model, n.x_px, n.y_px);
    EXPECT_NEAR(z.dx, n.dx_px, 1e-12);
    EXPECT_NEAR(z.dy, n.dy_px, 1e-12);
  }
}

TEST(ZoneModel, MeshOrientationFoundFromTheData) {
  // Transpose and flip the lattice: the mesh must still be ordered i↑x, j↑y.
  ResidualField f;
  f.intrinsics = {2896.0, 511.5, 511.5};
  f.n_az = 4;
  f.n_el = 3;
  for (int a = 0; a < 4; ++a)
    for (int e = 0; e < 3; ++e) {
      NodeResidual n;
      n.ia = a;
      n.ie = e;
      n.present = true;
      n.x_px = 800.0 - 250.0 * e;  // elevation moves the star along −x
      n.y_px = 100.0 + 250.0 * a;  // azimuth along +y
      n.dx_px = 0.01 * a;
      n.dy_px = 0.02 * e;
      f.nodes.push_back(n);
    }
  const MeshOrientation o = find_mesh_orientation(f);
  EXPECT_TRUE(o.transpose);
  EXPECT_TRUE(o.flip_i);
  EXPECT_FALSE(o.flip_j);
  const ZoneMesh m = build_zone_mesh(f, PolynomialModel{});
  EXPECT_EQ(m.nx, 3);
  EXPECT_EQ(m.ny, 4);
  EXPECT_LT(m.node_x[0], m.node_x[1]);
  EXPECT_LT(m.node_y[0], m.node_y[static_cast<std::size_t>(m.nx)]);
}

TEST(ZoneModel, MissingNodeSynthesisedWithZeroResidual) {
  const auto& faulty = starcal::test::faults_case().fit;
  const ZoneMesh& m = faulty.model.mesh;
  int synth = 0;
  for (std::size_t k = 0; k < m.node_synthesized.size(); ++k) {
    if (!m.node_synthesized[k]) continue;
    ++synth;
    const ZoneCorrection z = zone_correction(faulty.model, m.node_x[k], m.node_y[k]);
    const Eigen::Vector2d p = polynomial_correction(faulty.model.polynomial, m.node_x[k], m.node_y[k]);
    EXPECT_NEAR(z.dx, p.x(), 1e-9);
    EXPECT_NEAR(z.dy, p.y(), 1e-9);
    EXPECT_NE(z.cell_flags & kCellSynthesizedCorner, 0);
  }
  EXPECT_EQ(synth, 2);
}

}  // namespace
