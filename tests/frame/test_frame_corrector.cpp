// The frame batch (flight/frame_corrector.hpp) against correct_star(), star by
// star and bit for bit, in double, float and fixed point, over random meshes,
// flagged and disabled cells, stars on mesh edges and nodes, on the detector
// border, off the detector and non-finite; against the independent double
// reference (exhaustive cell search) over a dense sweep; and its count,
// capacity and null-pointer contract. Built as its own executable with the
// flags that let the compiler vectorise pass 1 (tests/CMakeLists.txt), so the
// vector code is what is checked on hosts with gathers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/runtime_scalars.hpp"
#include "support/synthetic_table.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

constexpr std::size_t kFrame = 2048;

using st::to_scalar;

template <typename V>
bool same_bits(const V& a, const V& b) {
  return std::memcmp(&a, &b, sizeof(V)) == 0;
}

template <typename S, std::size_t N>
struct Rig {
  sf::CoefficientTable<S, N, N> table;
  sf::StarFrame<S, kFrame> frame;
  S xs[kFrame + 8];
  S ys[kFrame + 8];
};

template <typename S, std::size_t N>
Rig<S, N>& rig() {
  static Rig<S, N> r;  // large: static, not on the stack
  return r;
}

/// Centroids that reach every branch: uniform over the detector, mesh nodes
/// and points on mesh edges (split-edge ties), the detector border (lo
/// inclusive, hi exclusive), a margin beyond it, and far and non-finite values.
std::vector<double> probe_points(const st::SyntheticModel& m, std::uint32_t seed, std::vector<double>& ys) {
  std::vector<double> xs;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> on_x(-0.5, m.width - 0.5), on_y(-0.5, m.height - 0.5);
  std::uniform_real_distribution<double> wide(-200.0, m.width + 200.0), t01(0.0, 1.0);
  auto add = [&](double x, double y) {
    xs.push_back(x);
    ys.push_back(y);
  };
  for (int k = 0; k < 900; ++k) add(on_x(rng), on_y(rng));
  for (int k = 0; k < 300; ++k) add(wide(rng), wide(rng));
  for (std::size_t n = 0; n < m.node_x.size() && xs.size() < 1500; ++n) add(m.node_x[n], m.node_y[n]);
  for (int k = 0; k < 300; ++k) {  // on the segment between two neighbouring nodes
    const int i = static_cast<int>(rng() % static_cast<unsigned>(m.nx - 1));
    const int j = static_cast<int>(rng() % static_cast<unsigned>(m.ny));
    const std::size_t a = static_cast<std::size_t>(j * m.nx + i), b = (k & 1) ? a + 1 : (j + 1 < m.ny ? a + m.nx : a + 1);
    const double t = t01(rng);
    add(m.node_x[a] + t * (m.node_x[b] - m.node_x[a]), m.node_y[a] + t * (m.node_y[b] - m.node_y[a]));
  }
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double border[] = {-0.5, std::nextafter(-0.5, -1.0), m.width - 0.5, std::nextafter(m.width - 0.5, 0.0),
                           0.0, -0.0, 1e30, -1e30, inf, -inf, nan};
  for (double b : border) {
    add(b, 500.25);
    add(400.75, b);
    add(b, b);
  }
  for (int k = 0; k < 40; ++k) {  // integers and just below them (the pixel phase wraps there)
    const double x = std::floor(on_x(rng)), y = std::floor(on_y(rng));
    add(x, y);
    add(std::nextafter(x, -1e9), std::nextafter(y, -1e9));
  }
  return xs;
}

template <typename S, std::size_t N>
void expect_frame_equals_single(const st::SyntheticModel& m, std::uint32_t seed) {
  auto& r = rig<S, N>();
  const auto bytes = st::pack(m, st::stored_kind_of<S>());
  ASSERT_FALSE(bytes.empty());
  ASSERT_EQ(sf::decode_table(bytes.data(), bytes.size(), r.table), sc::TableStatus::kOk);
  std::vector<double> yd;
  const std::vector<double> xd = probe_points(m, seed, yd);
  ASSERT_LE(xd.size(), kFrame);
  const std::size_t n = xd.size();
  for (std::size_t k = 0; k < n; ++k) {
    r.xs[k] = to_scalar<S>(xd[k]);
    r.ys[k] = to_scalar<S>(yd[k]);
  }
  ASSERT_EQ(sf::correct_frame(r.table, r.xs, r.ys, n, r.frame), n);
  ASSERT_EQ(r.frame.count, n);
  int redone = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto one = sf::correct_star(r.table, r.xs[k], r.ys[k]);
    ASSERT_TRUE(same_bits(r.frame.x_px[k], one.x_px)) << k << ": " << xd[k] << "," << yd[k];
    ASSERT_TRUE(same_bits(r.frame.y_px[k], one.y_px)) << k << ": " << xd[k] << "," << yd[k];
    ASSERT_TRUE(same_bits(r.frame.vx[k], one.v.x)) << k << ": " << xd[k] << "," << yd[k];
    ASSERT_TRUE(same_bits(r.frame.vy[k], one.v.y)) << k << ": " << xd[k] << "," << yd[k];
    ASSERT_TRUE(same_bits(r.frame.vz[k], one.v.z)) << k << ": " << xd[k] << "," << yd[k];
    ASSERT_EQ(r.frame.status[k], one.status) << k << ": " << xd[k] << "," << yd[k];
    redone += (one.status & (sc::kStarOffDetector | sc::kStarNonFinite)) != 0 ? 1 : 0;
  }
  EXPECT_GT(redone, 0);  // the probe reached the pass-2 stars
}

template <typename S>
class FrameCorrector : public ::testing::Test {};
using Scalars = ::testing::Types<double, float, sf::FixedPx>;
TYPED_TEST_SUITE(FrameCorrector, Scalars);

TYPED_TEST(FrameCorrector, EqualsCorrectStarBitForBitOverRandomMeshes) {
  using S = TypeParam;
  expect_frame_equals_single<S, 10>(st::default_model(), 1u);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::uint32_t trial = 0; trial < 6; ++trial) {
    st::MeshShape shape;
    shape.rotation = 0.05 * u(rng);
    shape.spacing = 60.0 + 20.0 * (u(rng) + 1.0);
    shape.jitter = 3.0 * (u(rng) + 1.0);
    shape.distortion = 3e-7 * u(rng);
    const auto nx = static_cast<std::uint16_t>(6 + trial * 2);
    const auto m = st::make_model(nx, static_cast<std::uint16_t>(nx + 1), shape, 100u + trial);
    expect_frame_equals_single<S, 24>(m, 200u + trial);
  }
}

// With an S-curve block: the S-curve step first in both, stars near
// integer coordinates (the phase's wrap) and near the detector border (the
// correction can move them off it) included in the probe.
TYPED_TEST(FrameCorrector, EqualsCorrectStarBitForBitWithScurve) {
  using S = TypeParam;
  expect_frame_equals_single<S, 10>(st::default_scurve_model(), 4u);
  auto m = st::make_model(12, 11, st::MeshShape{}, 77u);
  m.has_scurve = true;
  m.scurve = st::sawtooth_scurve(7, 0.3, 0.25, 400.0, 600.0, 500.0);  // large, off-centre, odd bin count
  expect_frame_equals_single<S, 24>(m, 5u);
}

TYPED_TEST(FrameCorrector, EqualsCorrectStarWithFlaggedAndDisabledCells) {
  using S = TypeParam;
  auto m = st::default_model(3u);
  m.flags[5] = starcal::common::kCellSynthesizedCorner;
  m.flags[40] = starcal::common::kCellDisabled;  // polynomial only
  m.flags[41] = static_cast<std::uint8_t>(starcal::common::kCellSynthesizedCorner | starcal::common::kCellDisabled);
  expect_frame_equals_single<S, 10>(m, 7u);
}

TYPED_TEST(FrameCorrector, CountCapacityAndNullPointers) {
  using S = TypeParam;
  auto& r = rig<S, 10>();
  const auto bytes = st::pack(st::default_model(), st::stored_kind_of<S>());
  ASSERT_EQ(sf::decode_table(bytes.data(), bytes.size(), r.table), sc::TableStatus::kOk);
  for (std::size_t k = 0; k < kFrame + 8; ++k) {
    r.xs[k] = to_scalar<S>(0.37 * static_cast<double>(k % 2000));
    r.ys[k] = to_scalar<S>(1000.0 - 0.41 * static_cast<double>(k % 2000));
  }
  EXPECT_EQ(sf::correct_frame(r.table, r.xs, r.ys, kFrame + 8, r.frame), kFrame);
  EXPECT_EQ(r.frame.count, kFrame);
  EXPECT_EQ(sf::correct_frame(r.table, r.xs, r.ys, static_cast<std::size_t>(-1), r.frame), kFrame);
  EXPECT_EQ(sf::correct_frame(r.table, r.xs, r.ys, 0u, r.frame), 0u);
  EXPECT_EQ(r.frame.count, 0u);
  EXPECT_EQ(sf::correct_frame(r.table, static_cast<const S*>(nullptr), r.ys, 5u, r.frame), 0u);
  EXPECT_EQ(sf::correct_frame(r.table, r.xs, static_cast<const S*>(nullptr), 5u, r.frame), 0u);
  EXPECT_EQ(r.frame.count, 0u);
  // Odd counts exercise the vector loop's remainder.
  for (std::size_t n : {1u, 7u, 15u, 17u, 33u}) {
    EXPECT_EQ(sf::correct_frame(r.table, r.xs + 3, r.ys + 3, n, r.frame), n);
    for (std::size_t k = 0; k < n; ++k) {
      const auto one = sf::correct_star(r.table, r.xs[k + 3], r.ys[k + 3]);
      ASSERT_TRUE(same_bits(r.frame.vx[k], one.v.x));
      ASSERT_EQ(r.frame.status[k], one.status);
    }
  }
}

/// The double frame against the independent reference: for points that one
/// cell contains (by the exhaustive search), the reference correction in that
/// cell to 1e-9 px; the grid's split bins choose the cell by an edge test,
/// and this is where a wrong choice would show.
TEST(FrameCorrectorReference, DenseSweepMatchesExhaustiveCellSearch) {
  auto& r = rig<double, 24>();
  st::MeshShape shape;
  shape.jitter = 4.0;
  const auto m = st::make_model(10, 10, shape, 9u);
  const auto bytes = st::pack(m, sc::ScalarKind::kF64);
  ASSERT_EQ(sf::decode_table(bytes.data(), bytes.size(), r.table), sc::TableStatus::kOk);
  int checked = 0;
  for (int row = 0; row < 200; ++row) {
    std::size_t n = 0;
    for (int col = 0; col < 200; ++col, ++n) {
      r.xs[n] = -0.5 + 1024.0 * col / 200.0 + 0.0137 * row;
      r.ys[n] = -0.5 + 1024.0 * row / 200.0 + 0.0211 * col;
    }
    ASSERT_EQ(sf::correct_frame(r.table, r.xs, r.ys, n, r.frame), n);
    for (std::size_t k = 0; k < n; ++k) {
      int count = 0;
      const int exact = st::exact_cell(m, r.xs[k], r.ys[k], &count);
      if (exact < 0 || count != 1) continue;
      double xc = 0, yc = 0;
      st::reference_correct(m, exact, r.xs[k], r.ys[k], xc, yc);
      ASSERT_NEAR(r.frame.x_px[k], xc, 1e-9) << r.xs[k] << "," << r.ys[k];
      ASSERT_NEAR(r.frame.y_px[k], yc, 1e-9) << r.xs[k] << "," << r.ys[k];
      ++checked;
    }
  }
  EXPECT_GT(checked, 30000);
}

/// The lookup grid resolves most on-detector stars without the exact lookup:
/// whole-cell and split bins together cover all but a small share of the
/// detector on a regular mesh (a regression in the grid builder shows here
/// long before it shows in a benchmark).
TEST(FrameCorrectorReference, GridLeavesFewBinsToTheExactLookup) {
  auto& r = rig<float, 10>();
  const auto bytes = st::pack(st::default_model(), sc::ScalarKind::kF32);
  ASSERT_EQ(sf::decode_table(bytes.data(), bytes.size(), r.table), sc::TableStatus::kOk);
  using T = sf::CoefficientTable<float, 10, 10>;
  int split = 0, slow = 0, total = 0;
  for (int k = 0; k < r.table.grid_nx * r.table.grid_ny; ++k) {
    const std::uint32_t e = r.table.grid[k];
    ++total;
    split += (e & T::kGridSplit) != 0u ? 1 : 0;
    slow += (e & T::kGridCellMask) == T::kGridSlow ? 1 : 0;
  }
  EXPECT_GT(split, total / 10);  // edges cross many bins: they must be split, not slow
  EXPECT_LT(slow, total / 10) << slow << " of " << total << " bins need the exact lookup";
}

}  // namespace
