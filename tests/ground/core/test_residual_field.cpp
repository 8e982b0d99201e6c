// The residual field (the paper's eq. 5): Δ = ideal − actual at every node,
// the ideal point also at nodes without data.
#include <gtest/gtest.h>

#include <vector>

#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/core/residual_field.hpp"

namespace {

using namespace starcal::ground;

constexpr Intrinsics kIntrinsics{2900.0, 511.3, 514.8};
constexpr Alignment kAlignment{0.004, -0.002, 0.0173};

/// Two frames per node of a 4 x 4 lattice (±6 deg), centroids = ideal + shift;
/// node (skip_ia, skip_ie) left out when skip_ia >= 0.
Campaign campaign(double shift_x, double shift_y, int skip_ia = -1, int skip_ie = -1) {
  std::vector<TurntableRow> rows;
  std::vector<std::size_t> lines;
  const Eigen::Matrix3d A = alignment_matrix(kAlignment);
  for (int ia = 0; ia < 4; ++ia) {
    for (int ie = 0; ie < 4; ++ie) {
      if (ia == skip_ia && ie == skip_ie) continue;
      const double az = -6.0 + 4.0 * ia, el = -6.0 + 4.0 * ie;
      const Eigen::Vector2d p = pinhole_project(kIntrinsics, A * turntable_direction(az * kDegToRad, el * kDegToRad));
      for (int frame = 0; frame < 2; ++frame) {
        rows.push_back({az, el, p.x() + shift_x, p.y() + shift_y});
        lines.push_back(rows.size() + 1);
      }
    }
  }
  return build_campaign(rows, lines, "test");
}

TEST(ResidualField, ZeroWhereTheCentroidsAreIdeal) {
  const ResidualField f = compute_residual_field(campaign(0.0, 0.0), kIntrinsics, kAlignment);
  EXPECT_EQ(f.n_az, 4);
  EXPECT_EQ(f.n_el, 4);
  ASSERT_EQ(f.nodes.size(), 16u);
  EXPECT_EQ(f.present_count(), 16u);
  for (const auto& n : f.nodes) {
    EXPECT_NEAR(n.dx_px, 0.0, 1e-9);
    EXPECT_NEAR(n.dy_px, 0.0, 1e-9);
  }
}

TEST(ResidualField, IsIdealMinusActual) {
  const ResidualField f = compute_residual_field(campaign(0.25, -0.5), kIntrinsics, kAlignment);
  for (const auto& n : f.nodes) {
    EXPECT_NEAR(n.dx_px, -0.25, 1e-9);
    EXPECT_NEAR(n.dy_px, 0.5, 1e-9);
    EXPECT_NEAR(n.ideal_x_px - n.x_px, n.dx_px, 1e-12);
    EXPECT_NEAR(n.ideal_y_px - n.y_px, n.dy_px, 1e-12);
  }
}

TEST(ResidualField, MissingNodeKeepsItsIdealPointAndNoResidual) {
  const Campaign c = campaign(0.0, 0.0, 2, 1);
  const ResidualField f = compute_residual_field(c, kIntrinsics, kAlignment);
  const ResidualField full = compute_residual_field(campaign(0.0, 0.0), kIntrinsics, kAlignment);
  ASSERT_EQ(f.nodes.size(), 16u);
  EXPECT_EQ(f.present_count(), 15u);
  const NodeResidual& hole = f.nodes[static_cast<std::size_t>(2 * f.n_el + 1)];
  EXPECT_FALSE(hole.present);
  EXPECT_EQ(hole.dx_px, 0.0);
  EXPECT_EQ(hole.dy_px, 0.0);
  const NodeResidual& same = full.nodes[static_cast<std::size_t>(2 * full.n_el + 1)];
  EXPECT_NEAR(hole.ideal_x_px, same.ideal_x_px, 1e-12);
  EXPECT_NEAR(hole.ideal_y_px, same.ideal_y_px, 1e-12);
}

}  // namespace
