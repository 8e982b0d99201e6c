// evaluation: 3-sigma figures, angle errors, the best rotation and the
// boundary jump, on inputs whose answers are known.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/fit/evaluation.hpp"

namespace {

using namespace starcal::ground;

/// Adds a constant offset to every centroid.
class ConstantModel final : public DistortionModel {
 public:
  ConstantModel(double dx, double dy) : d_(dx, dy) {}
  std::string_view name() const override { return "constant"; }
  Eigen::Vector2d correction(double, double) const override { return d_; }

 private:
  Eigen::Vector2d d_;
};

constexpr Intrinsics kIntrinsics{2900.0, 511.3, 514.8};
constexpr Alignment kAlignment{0.004, -0.002, 0.0173};

TEST(Evaluation, ThreeSigmaIsThreeSampleDeviationsInArcsec) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector2d> e;
  for (int k = 0; k < 500; ++k) e.emplace_back(1e-5 * n(rng) + 2e-6, 3e-5 * n(rng) - 1e-6);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& v : e) mean += v;
  mean /= static_cast<double>(e.size());
  Eigen::Vector2d ss = Eigen::Vector2d::Zero();
  for (const auto& v : e) ss += (v - mean).cwiseAbs2();
  const AxisFigures f = three_sigma(e);
  EXPECT_EQ(f.points, e.size());
  EXPECT_NEAR(f.x_3sigma_arcsec, 3.0 * std::sqrt(ss.x() / 499.0) * kArcsecPerRad, 1e-9);
  EXPECT_NEAR(f.y_3sigma_arcsec, 3.0 * std::sqrt(ss.y() / 499.0) * kArcsecPerRad, 1e-9);
  EXPECT_NEAR(f.x_mean_arcsec, mean.x() * kArcsecPerRad, 1e-12);
  EXPECT_NEAR(f.y_mean_arcsec, mean.y() * kArcsecPerRad, 1e-12);
  double max_x = 0.0, max_y = 0.0;
  for (const auto& v : e) {
    max_x = std::max(max_x, std::abs(v.x()));
    max_y = std::max(max_y, std::abs(v.y()));
  }
  EXPECT_NEAR(f.x_max_arcsec, max_x * kArcsecPerRad, 1e-12);
  EXPECT_NEAR(f.y_max_arcsec, max_y * kArcsecPerRad, 1e-12);
  EXPECT_GT(f.y_max_arcsec, f.y_3sigma_arcsec / 3.0);
  const AxisFigures none = three_sigma({});
  EXPECT_EQ(none.points, 0u);
  EXPECT_EQ(none.x_3sigma_arcsec, 0.0);
}

TEST(Evaluation, ReferenceVectorIsTheAlignedTurntableDirection) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-9.0, 9.0);
  for (int k = 0; k < 100; ++k) {
    const double az = u(rng), el = u(rng);
    const Eigen::Vector3d lr = reference_vector(kAlignment, az, el);
    EXPECT_NEAR(lr.norm(), 1.0, 1e-15);
    const Eigen::Vector3d w = alignment_matrix(kAlignment) * turntable_direction(az * kDegToRad, el * kDegToRad);
    EXPECT_LT((lr - w.normalized()).norm(), 1e-15);
  }
}

TEST(Evaluation, AngleErrorsVanishWhenTheModelUndoesTheDistortion) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  std::vector<EvalPoint> exact, shifted;
  const Eigen::Matrix3d A = alignment_matrix(kAlignment);
  for (int k = 0; k < 200; ++k) {
    const double az = u(rng), el = u(rng);
    const Eigen::Vector2d p = pinhole_project(kIntrinsics, A * turntable_direction(az * kDegToRad, el * kDegToRad));
    exact.push_back({az, el, p.x(), p.y()});
    shifted.push_back({az, el, p.x() - 0.7, p.y() + 0.4});
  }
  const ConstantModel none(0.0, 0.0), undo(0.7, -0.4);
  for (const auto& e : angle_errors(none, kIntrinsics, kAlignment, exact)) EXPECT_LT(e.norm() * kArcsecPerRad, 1e-6);
  for (const auto& e : angle_errors(undo, kIntrinsics, kAlignment, shifted)) EXPECT_LT(e.norm() * kArcsecPerRad, 1e-6);
  // Not undone: an offset of 0.7 px is about 0.7 / f rad on one axis.
  const auto wrong = three_sigma(angle_errors(none, kIntrinsics, kAlignment, shifted));
  EXPECT_GT(std::abs(wrong.x_mean_arcsec) + std::abs(wrong.y_mean_arcsec), 0.5 * 0.4 / 2900.0 * kArcsecPerRad);
}

TEST(Evaluation, BestRotationRecoversARandomRotation) {
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3d R = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
    std::vector<Eigen::Vector3d> from, to;
    for (int k = 0; k < 10; ++k) {
      from.push_back(Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized());
      to.push_back(R * from.back());
    }
    const Eigen::Matrix3d B = best_rotation(from, to);
    EXPECT_LT((B - R).norm(), 1e-12) << "trial " << trial;
    EXPECT_NEAR(B.determinant(), 1.0, 1e-12);
  }
  EXPECT_THROW(best_rotation({}, {}), std::invalid_argument);
}

/// A 4 x 3-node rectangular mesh (3 x 2 cells), polynomial zero, cell terms zero.
CalibrationModel flat_mesh() {
  CalibrationModel m;
  m.intrinsics = kIntrinsics;
  ZoneMesh& z = m.mesh;
  z.nx = 4;
  z.ny = 3;
  for (int j = 0; j < z.ny; ++j) {
    for (int i = 0; i < z.nx; ++i) {
      z.node_x.push_back(100.0 + 300.0 * i);
      z.node_y.push_back(150.0 + 350.0 * j);
      z.node_synthesized.push_back(0);
    }
  }
  z.inv_cell_size = 1.0 / 300.0;
  const std::size_t cells = 6;
  z.gx.assign(cells, {0.0, 0.0, 0.0, 0.0});
  z.gy.assign(cells, {0.0, 0.0, 0.0, 0.0});
  z.cell_flags.assign(cells, 0);
  return m;
}

TEST(Evaluation, BoundaryJumpSamplesEveryInteriorEdge) {
  const CalibrationModel flat = flat_mesh();
  const BoundaryJump j = boundary_jump(flat, 7);
  // Interior edges of 3 x 2 cells: 2 x 2 vertical, 1 x 3 horizontal.
  EXPECT_EQ(j.edges, 7u);
  EXPECT_EQ(j.samples.size(), 7u * 7u);
  EXPECT_EQ(j.max_arcsec, 0.0);
  EXPECT_EQ(j.rms_arcsec, 0.0);

  // One cell (i = 1, j = 0) shifted by 1 px in x: the jump on its three
  // interior edges is the angle of 1 px, elsewhere zero.
  CalibrationModel step = flat;
  step.mesh.gx[1] = {1.0, 0.0, 0.0, 0.0};
  const BoundaryJump s = boundary_jump(step, 5);
  const double one_px = 1.0 / kIntrinsics.f_px * kArcsecPerRad;
  std::size_t jumped = 0;
  for (const auto& p : s.samples) {
    if (p.jump_arcsec > 0.0) {
      ++jumped;
      EXPECT_NEAR(p.jump_arcsec, one_px, 0.02 * one_px);
    }
  }
  EXPECT_EQ(jumped, 3u * 5u);
  EXPECT_NEAR(s.max_arcsec, one_px, 0.02 * one_px);
  EXPECT_NEAR(s.three_sigma_arcsec, 3.0 * s.rms_arcsec, 1e-12);

  // A disabled cell's edges are not sampled.
  CalibrationModel off = flat;
  off.mesh.cell_flags[1] = kCellDisabled;
  EXPECT_EQ(boundary_jump(off, 5).edges, 7u - 3u);
}

}  // namespace
