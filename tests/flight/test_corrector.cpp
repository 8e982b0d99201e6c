// The corrector against an independent double reference (exhaustive
// point-in-quadrilateral search, straightforward eq. 7/8/10), the bounded
// lookup against the exact search over a dense sweep, the rim rule, the
// per-star flags, batches, and property tests over random meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

using TableD = sf::CoefficientTable<double, 24, 24>;
using TableF = sf::CoefficientTable<float, 24, 24>;
using TableQ = sf::CoefficientTable<sf::FixedPx, 24, 24>;

TableD& table_d() { static TableD t; return t; }
TableF& table_f() { static TableF t; return t; }
TableQ& table_q() { static TableQ t; return t; }

template <typename Table>
void load(const st::SyntheticModel& m, sc::ScalarKind kind, Table& t) {
  const auto bytes = st::pack(m, kind);
  ASSERT_FALSE(bytes.empty());
  ASSERT_EQ(sf::decode_table(bytes.data(), bytes.size(), t), sc::TableStatus::kOk);
}

/// Sweeps a grid over the detector (and a margin beyond it) and checks, for
/// each point: the walk's cell contains the point whenever any cell does;
/// extrapolated iff no cell contains it; the double correction equals the
/// reference with that cell to 1e-9 px.
void sweep_and_check(const st::SyntheticModel& m, int steps, double margin) {
  auto& t = table_d();
  load(m, sc::ScalarKind::kF64, t);
  int inside = 0, outside = 0;
  for (int a = 0; a <= steps; ++a) {
    for (int b = 0; b <= steps; ++b) {
      const double x = -margin + (m.width + 2 * margin) * a / steps + 0.123;
      const double y = -margin + (m.height + 2 * margin) * b / steps + 0.456;
      const sf::detail::CellHit hit = sf::detail::locate_cell(t, x, y);
      const int ci = hit.j * (m.nx - 1) + hit.i;
      int count = 0;
      const int exact = st::exact_cell(m, x, y, &count);
      if (exact >= 0) {
        ++inside;
        ASSERT_TRUE(st::cell_contains(m, ci, x, y)) << x << "," << y << " walk " << ci << " exact " << exact;
        ASSERT_FALSE(hit.extrapolated) << x << "," << y;
      } else {
        ++outside;
        ASSERT_TRUE(hit.extrapolated) << x << "," << y;
        ASSERT_EQ(ci, st::rim_cell(m, x, y)) << x << "," << y;
      }
      const auto r = sf::correct_star(t, x, y);
      double xc = 0, yc = 0;
      st::reference_correct(m, ci, x, y, xc, yc);
      ASSERT_NEAR(r.x_px, xc, 1e-9);
      ASSERT_NEAR(r.y_px, yc, 1e-9);
      double v[3];
      st::reference_vector(m, xc, yc, v);
      ASSERT_NEAR(r.v.x, v[0], 1e-14);
      ASSERT_NEAR(r.v.y, v[1], 1e-14);
      ASSERT_NEAR(r.v.z, v[2], 1e-14);
      const bool off = !(x >= -0.5 && x < m.width - 0.5 && y >= -0.5 && y < m.height - 0.5);
      ASSERT_EQ((r.status & sc::kStarOffDetector) != 0, off);
      ASSERT_EQ((r.status & sc::kStarExtrapolated) != 0, exact < 0);
    }
  }
  EXPECT_GT(inside, 0);
  EXPECT_GT(outside, 0);
}

}  // namespace

TEST(Corrector, DoubleMatchesReferenceAndExactCellOverDenseSweep) {
  sweep_and_check(st::default_model(), 600, 40.0);
}

TEST(Corrector, RandomMeshesRotatedAndDistorted) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 25; ++trial) {
    st::MeshShape shape;
    shape.rotation = (u(rng) - 0.5) * 0.6;   // up to ±17°
    const std::uint16_t nx = static_cast<std::uint16_t>(2 + static_cast<int>(u(rng) * 15));
    const std::uint16_t ny = static_cast<std::uint16_t>(2 + static_cast<int>(u(rng) * 15));
    const int nmax = nx > ny ? nx : ny;
    shape.spacing = 700.0 / nmax * (0.8 + 0.4 * u(rng));
    shape.distortion = (u(rng) - 0.5) * 6e-7;
    shape.skew = (u(rng) - 0.5) * 4e-4;
    shape.jitter = 0.08 * shape.spacing * u(rng);
    shape.cx = 512 + (u(rng) - 0.5) * 60;
    shape.cy = 512 + (u(rng) - 0.5) * 60;
    auto m = st::make_model(nx, ny, shape, 100u + static_cast<std::uint32_t>(trial));
    m.inv_cell = 1.0 / shape.spacing;
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " nx " << nx << " ny " << ny);
    sweep_and_check(m, 150, 60.0);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(Corrector, RimClampsByIndexAndFlags) {
  const auto m = st::default_model();
  auto& t = table_d();
  load(m, sc::ScalarKind::kF64, t);
  // Far left of the mesh, at mid height: column 0, extrapolated.
  const sf::detail::CellHit h = sf::detail::locate_cell(t, 2.0, 512.0);
  EXPECT_EQ(h.i, 0);
  EXPECT_TRUE(h.extrapolated);
  // Far top-right corner: the corner cell by index.
  const sf::detail::CellHit c = sf::detail::locate_cell(t, 1020.0, 1020.0);
  EXPECT_EQ(c.i, m.nx - 2);
  EXPECT_EQ(c.j, m.ny - 2);
  EXPECT_TRUE(c.extrapolated);
  // All three scalars agree on the border cell for points just outside the rim.
  auto& tf = table_f();
  auto& tq = table_q();
  load(m, sc::ScalarKind::kF64, tf);
  load(m, sc::ScalarKind::kF64, tq);
  for (int k = 0; k < 200; ++k) {
    const double y = 80.0 + 4.3 * k;
    const double x = m.node_x[0] - 30.0;
    const sf::detail::CellHit hd = sf::detail::locate_cell(t, x, y);
    const sf::detail::CellHit hf = sf::detail::locate_cell(tf, static_cast<float>(x), static_cast<float>(y));
    const sf::detail::CellHit hq = sf::detail::locate_cell(tq, sf::fixed_from_double<16>(x).raw(), sf::fixed_from_double<16>(y).raw());
    EXPECT_EQ(hd.i, 0);
    EXPECT_EQ(hf.i, 0);
    EXPECT_EQ(hq.i, 0);
  }
}

TEST(Corrector, FlagsNonFiniteOffDetectorAndFlaggedCells) {
  auto m = st::default_model();
  m.flags[0] = starcal::common::kCellSynthesizedCorner;
  m.flags[m.cells() - 1] = starcal::common::kCellDisabled;  // polynomial only
  auto& t = table_d();
  load(m, sc::ScalarKind::kF64, t);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {nan, inf, -inf}) {
    const auto r = sf::correct_star(t, bad, 100.0);
    EXPECT_EQ(r.status, sc::kStarNonFinite);
    EXPECT_EQ(r.v.x, 0.0);
    EXPECT_EQ(r.v.z, 0.0);
    EXPECT_EQ(sf::correct_star(t, 100.0, bad).status, sc::kStarNonFinite);
  }
  const auto off = sf::correct_star(t, -3.0, 500.0);
  EXPECT_NE(off.status & sc::kStarOffDetector, 0);
  EXPECT_NE(off.status & sc::kStarExtrapolated, 0);
  EXPECT_NEAR(off.v.x * off.v.x + off.v.y * off.v.y + off.v.z * off.v.z, 1.0, 1e-15);
  const auto huge = sf::correct_star(t, 1e300, -1e300);  // defined, flagged, no UB
  EXPECT_NE(huge.status & sc::kStarOffDetector, 0);
  // A point inside cell 0 and inside the last cell.
  const int a = 0;
  const double px = 0.25 * (m.node_x[a] + m.node_x[a + 1] + m.node_x[a + m.nx] + m.node_x[a + m.nx + 1]);
  const double py = 0.25 * (m.node_y[a] + m.node_y[a + 1] + m.node_y[a + m.nx] + m.node_y[a + m.nx + 1]);
  EXPECT_EQ(sf::correct_star(t, px, py).status, sc::kStarFlaggedCell);
  const std::size_t l = static_cast<std::size_t>((m.ny - 2) * m.nx + (m.nx - 2));
  const double lx = 0.25 * (m.node_x[l] + m.node_x[l + 1] + m.node_x[l + m.nx] + m.node_x[l + m.nx + 1]);
  const double ly = 0.25 * (m.node_y[l] + m.node_y[l + 1] + m.node_y[l + m.nx] + m.node_y[l + m.nx + 1]);
  const auto rl = sf::correct_star(t, lx, ly);
  EXPECT_EQ(rl.status, sc::kStarFlaggedCell);
  double xc = 0, yc = 0;
  st::reference_correct(m, static_cast<int>(m.cells() - 1), lx, ly, xc, yc);  // polynomial only
  EXPECT_NEAR(rl.x_px, xc, 1e-9);
  // Fixed point flags off-detector too, and clamps far inputs into its box.
  auto& tq = table_q();
  load(m, sc::ScalarKind::kFixed, tq);
  const auto rq = sf::correct_star(tq, sf::FixedPx::from_int(-20000), sf::FixedPx::from_int(30000));
  EXPECT_NE(rq.status & sc::kStarOffDetector, 0);
  EXPECT_NE(rq.status & sc::kStarExtrapolated, 0);
}

TEST(Corrector, BatchEqualsSingleAndClampsCount) {
  const auto m = st::default_model();
  auto& tf = table_f();
  load(m, sc::ScalarKind::kF32, tf);
  static float xs[sf::kMaxBatchStars + 10], ys[sf::kMaxBatchStars + 10];
  static sf::CorrectedStar<float, float> out[sf::kMaxBatchStars + 10];
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.5f, 1023.5f);
  for (std::size_t k = 0; k < sf::kMaxBatchStars + 10; ++k) {
    xs[k] = u(rng);
    ys[k] = u(rng);
  }
  EXPECT_EQ(sf::correct_batch(tf, xs, ys, 1000, out), 1000u);
  for (std::size_t k = 0; k < 1000; ++k) {
    const auto r = sf::correct_star(tf, xs[k], ys[k]);
    ASSERT_EQ(out[k].v.x, r.v.x);
    ASSERT_EQ(out[k].status, r.status);
  }
  EXPECT_EQ(sf::correct_batch(tf, xs, ys, sf::kMaxBatchStars + 10, out), sf::kMaxBatchStars);
  EXPECT_EQ(sf::correct_batch(tf, xs, ys, static_cast<std::size_t>(-1), out), sf::kMaxBatchStars);
  EXPECT_EQ(sf::correct_batch(tf, static_cast<const float*>(nullptr), ys, 5, out), 0u);
}

TEST(Corrector, FixedCellMatchesDoubleCellAwayFromEdges) {
  const auto m = st::default_model(3);
  auto& t = table_d();
  auto& tq = table_q();
  load(m, sc::ScalarKind::kF64, t);
  load(m, sc::ScalarKind::kFixed, tq);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.5, 1023.5);
  int differ = 0;
  for (int k = 0; k < 200000; ++k) {
    const double x = u(rng), y = u(rng);
    const sf::detail::CellHit hd = sf::detail::locate_cell(t, x, y);
    const sf::detail::CellHit hq = sf::detail::locate_cell(tq, sf::fixed_from_double<16>(x).raw(), sf::fixed_from_double<16>(y).raw());
    if (hd.i != hq.i || hd.j != hq.j) ++differ;  // only within rounding of an edge
  }
  EXPECT_LT(differ, 20);
}
