// The exact lookup (exact_lookup_mesh.hpp, TableInfo::exact_lookup): which
// meshes need it (stored_geometry.hpp, well_conditioned_cell), and that with
// it float, double and fixed point find every star the same cell with the
// same status bits, where before each found its own near the line of a
// folded disabled cell's edge (found by tests/fuzz/fuzz_table_diff.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/flight/stored_geometry.hpp"
#include "support/synthetic_table.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

using Bytes = std::vector<std::uint8_t>;
using sf::detail::stored_geometry::NodeQ16;

template <typename S>
sf::CoefficientTable<S, 16, 16>& slot() {
  static sf::CoefficientTable<S, 16, 16> t;
  return t;
}

bool convex_in_double(const double (&x)[4], const double (&y)[4]) {  // ring A, B, D, C
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) % 4, m = (k + 2) % 4;
    if (!((x[n] - x[k]) * (y[m] - y[n]) - (y[n] - y[k]) * (x[m] - x[n]) > 0.0)) return false;
  }
  return true;
}

NodeQ16 q16(double x, double y) {
  return {static_cast<std::int32_t>(std::lround(x * 65536.0)), static_cast<std::int32_t>(std::lround(y * 65536.0))};
}

// The property the lookup relies on: a well-conditioned cell stays strictly
// convex however each of its nodes moves by up to 1/128 px (half the slack;
// the other half covers the Q8 truncation and the second-order term), so a
// floating runtime's rounding of its nodes (at most 2^-9 px) cannot fold it.
// Over random quadrilaterals from 0.01 px to 300 px across, many of them
// nearly degenerate; and a well-conditioned cell is strictly convex in Q16.
TEST(ExactLookup, AWellConditionedCellStaysConvexUnderAnyMoveWithinHalfItsSlack) {
  std::mt19937_64 rng(41u);
  std::uniform_real_distribution<double> pos(0.0, 8000.0), unit(-1.0, 1.0), logsize(-2.0, 2.5);
  int good = 0, bad = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const double size = std::pow(10.0, logsize(rng)), cx = pos(rng), cy = pos(rng);
    // A square's corners, each moved by up to `wobble` of the size: some fold.
    const double wobble = trial % 2 == 0 ? 0.3 : 0.6;
    const double sx[4] = {0, 1, 1, 0}, sy[4] = {0, 0, 1, 1};  // ring A, B, D, C
    double x[4], y[4];
    NodeQ16 n[4];
    for (int k = 0; k < 4; ++k) {
      n[k] = q16(cx + size * (sx[k] + wobble * unit(rng)), cy + size * (sy[k] + wobble * unit(rng)));
      x[k] = n[k].x / 65536.0;
      y[k] = n[k].y / 65536.0;
    }
    // well_conditioned_cell and cell_convex take the corners as A, B, C, D.
    const bool wc = sf::detail::stored_geometry::well_conditioned_cell(n[0], n[1], n[3], n[2]);
    if (!wc) {
      ++bad;
      continue;
    }
    ++good;
    ASSERT_TRUE(sf::detail::stored_geometry::cell_convex(n[0], n[1], n[3], n[2])) << trial;
    for (int move = 0; move < 16; ++move) {
      double mx[4], my[4];
      for (int k = 0; k < 4; ++k) {
        const double a = 6.283185307179586 * unit(rng), r = (move < 8 ? 1.0 : std::fabs(unit(rng))) / 128.0;
        mx[k] = x[k] + r * std::cos(a);
        my[k] = y[k] + r * std::sin(a);
      }
      ASSERT_TRUE(convex_in_double(mx, my)) << "trial " << trial << ", size " << size;
    }
  }
  EXPECT_GT(good, 5000);
  EXPECT_GT(bad, 2000);
}

/// The default 10 x 10 mesh with cell (3, 4) folded as the fuzz target's
/// table was: its upper-left corner (3, 5) moved to `drop` px below its
/// lower-left corner (3, 4), a fraction of a pixel to the right, so that its
/// left edge is shorter than a pixel and runs backwards, and the line through
/// it crosses the cell's inside. Every cell that is then not convex is
/// disabled (as the ground's packer does). Nodes at thirds of a pixel: not
/// held exactly by float or Q16.
st::SyntheticModel folded_model(double drop, st::SyntheticModel m = st::default_model()) {
  for (double& v : m.node_x) v += 1.0 / 3.0;
  for (double& v : m.node_y) v += 1.0 / 3.0;
  const int nx = m.nx, a = 4 * nx + 3, c = 5 * nx + 3;
  m.node_x[c] = m.node_x[a] + 0.4137;
  m.node_y[c] = m.node_y[a] - drop;
  for (int j = 0; j + 1 < m.ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int p = j * nx + i, ring[4] = {p, p + 1, p + nx + 1, p + nx};
      double x[4], y[4];
      for (int k = 0; k < 4; ++k) {
        x[k] = m.node_x[static_cast<std::size_t>(ring[k])];
        y[k] = m.node_y[static_cast<std::size_t>(ring[k])];
      }
      if (!convex_in_double(x, y)) m.flags[static_cast<std::size_t>(j * (nx - 1) + i)] = sc::kCellDisabled;
    }
  }
  return m;
}

template <typename S>
sc::TableStatus load(const Bytes& b) {
  return sf::decode_table(b.data(), b.size(), slot<S>());
}

std::uint32_t slow_bins(const sf::CoefficientTable<float, 16, 16>& t) {
  std::uint32_t n = 0;
  for (int k = 0; k < t.grid_nx * t.grid_ny; ++k) n += t.grid[k] == t.kGridSlow ? 1u : 0u;
  return n;
}

}  // namespace

// Which meshes need the exact lookup: the default one does not (the grid
// resolves most bins), a folded one does in every runtime (no bin resolves).
TEST(ExactLookup, OnlyAnIllConditionedMeshIsLocatedExactly) {
  const Bytes plain = st::pack(st::default_model(), sc::ScalarKind::kF64);
  ASSERT_EQ(load<float>(plain), sc::TableStatus::kOk);
  EXPECT_EQ(slot<float>().info.exact_lookup, 0u);
  const std::uint32_t bins = static_cast<std::uint32_t>(slot<float>().grid_nx * slot<float>().grid_ny);
  EXPECT_LT(slow_bins(slot<float>()), bins / 4u);
  const Bytes folded = st::pack(folded_model(0.36), sc::ScalarKind::kF64);
  ASSERT_FALSE(folded.empty());
  ASSERT_EQ(load<double>(folded), sc::TableStatus::kOk);
  ASSERT_EQ(load<float>(folded), sc::TableStatus::kOk);
  ASSERT_EQ(load<sf::FixedPx>(folded), sc::TableStatus::kOk);
  EXPECT_EQ(slot<double>().info.exact_lookup, 1u);
  EXPECT_EQ(slot<float>().info.exact_lookup, 1u);
  EXPECT_EQ(slot<sf::FixedPx>().info.exact_lookup, 1u);
  EXPECT_EQ(slow_bins(slot<float>()), static_cast<std::uint32_t>(slot<float>().grid_nx * slot<float>().grid_ny));
}

// Stars along the lines through every edge of the folded mesh's disabled
// cells, up to 150 px beyond the edges and within 2^-9 px of the lines, and
// stars over the whole clamp box: every runtime gives each the same status
// bits (the table's own corrector, grid and walk) and the same cell (the
// lookup itself). Before, float put some of them on the other side of the
// short edge's line and its walk ended in no cell (status 3 against 2).
TEST(ExactLookup, EveryRuntimeFindsEveryStarOfAFoldedMeshTheSameCell) {
  for (double drop : {0.36, 0.05, 2.0}) {
    const st::SyntheticModel m = folded_model(drop);
    const Bytes b = st::pack(m, sc::ScalarKind::kF64);
    ASSERT_EQ(load<double>(b), sc::TableStatus::kOk);
    ASSERT_EQ(load<float>(b), sc::TableStatus::kOk);
    ASSERT_EQ(load<sf::FixedPx>(b), sc::TableStatus::kOk);
    std::vector<std::pair<double, double>> probes;
    const int nx = m.nx;
    for (int j = 0; j + 1 < m.ny; ++j) {
      for (int i = 0; i + 1 < nx; ++i) {
        if (m.flags[static_cast<std::size_t>(j * (nx - 1) + i)] == 0u) continue;
        const int p = j * nx + i, ring[4] = {p, p + 1, p + nx + 1, p + nx};
        for (int k = 0; k < 4; ++k) {
          const double ax = m.node_x[static_cast<std::size_t>(ring[k])], ay = m.node_y[static_cast<std::size_t>(ring[k])];
          const double dx = m.node_x[static_cast<std::size_t>(ring[(k + 1) % 4])] - ax;
          const double dy = m.node_y[static_cast<std::size_t>(ring[(k + 1) % 4])] - ay;
          const double len = std::hypot(dx, dy);
          for (int s = -300; s <= 300; ++s) {
            const double along = 0.5 * s / len;  // every half pixel, beyond both ends
            for (int o = -4; o <= 4; ++o) {
              const double off = o / 2048.0 / len;
              probes.push_back({ax + along * dx - off * dy, ay + along * dy + off * dx});
            }
          }
        }
      }
    }
    std::mt19937_64 rng(7u);
    std::uniform_real_distribution<double> box(-256.0, 1280.0);
    for (int k = 0; k < 20000; ++k) probes.push_back({box(rng), box(rng)});
    int compared = 0, flagged = 0;
    for (const auto& [x0, y0] : probes) {
      // On the Q16 grid (so double and fixed point get one value), then the
      // value float holds, which double is given too when compared with float.
      const double x = std::round(x0 * 65536.0) / 65536.0, y = std::round(y0 * 65536.0) / 65536.0;
      const float xf = static_cast<float>(x), yf = static_cast<float>(y);
      const auto rd = sf::correct_star(slot<double>(), x, y);
      const auto rdf = sf::correct_star(slot<double>(), double(xf), double(yf));
      const auto rf = sf::correct_star(slot<float>(), xf, yf);
      const auto rq = sf::correct_star(slot<sf::FixedPx>(), sf::fixed_from_double<16>(x), sf::fixed_from_double<16>(y));
      ASSERT_EQ(rdf.status, rf.status) << "double and float at (" << xf << ", " << yf << "), drop " << drop;
      ASSERT_EQ(rd.status, rq.status) << "double and fixed at (" << x << ", " << y << "), drop " << drop;
      const auto hd = sf::detail::locate_cell(slot<double>(), double(xf), double(yf));
      const auto hf = sf::detail::locate_cell(slot<float>(), xf, yf);
      ASSERT_EQ(hd.cell_index, hf.cell_index) << xf << ", " << yf;
      ASSERT_EQ(hd.extrapolated, hf.extrapolated) << xf << ", " << yf;
      const auto hq = sf::detail::locate_cell(slot<sf::FixedPx>(), sf::fixed_from_double<16>(x).raw(),
                                              sf::fixed_from_double<16>(y).raw());
      const auto hdq = sf::detail::locate_cell(slot<double>(), x, y);
      ASSERT_EQ(hdq.cell_index, hq.cell_index) << x << ", " << y;
      ASSERT_EQ(hdq.extrapolated, hq.extrapolated) << x << ", " << y;
      ++compared;
      flagged += (rd.status & sc::kStarFlaggedCell) != 0 ? 1 : 0;
    }
    EXPECT_GT(compared, 40000);
    EXPECT_GT(flagged, 1000);  // the probes do reach the disabled cells
  }
}

// The exact lookup's integers are the fixed-point runtime's, whose ranges
// hold up to 8192 px: a floating runtime refuses a wider detector with a
// mesh that needs it (the fixed-point runtime refuses every such detector),
// and loads it when the mesh does not.
TEST(ExactLookup, AWiderDetectorThanTheFixedPointLimitWithAFoldedMeshIsRefused) {
  // The default mesh scaled to a 9000-px detector: 10 x 10 nodes 950 px apart.
  st::MeshShape shape;
  shape.spacing = 950.0;
  shape.distortion = 1e-11;
  shape.skew = 1e-6;
  shape.cx = shape.cy = 4500.0;
  auto widen = [&shape]() {
    st::SyntheticModel m = st::make_model(10, 10, shape, 1u);
    m.width = m.height = 9000;
    m.f = 14000.0;
    m.x0 = m.y0 = m.centre_x = m.centre_y = 4500.3;
    m.inv_scale = 1.0 / 4500.0;
    return m;
  };
  const Bytes folded = st::pack(folded_model(0.36, widen()), sc::ScalarKind::kF64);
  const Bytes plain = st::pack(widen(), sc::ScalarKind::kF64);
  ASSERT_FALSE(folded.empty());
  ASSERT_FALSE(plain.empty());
  EXPECT_EQ(load<double>(folded), sc::TableStatus::kBadMesh);
  EXPECT_EQ(load<float>(folded), sc::TableStatus::kBadMesh);
  EXPECT_EQ(load<sf::FixedPx>(folded), sc::TableStatus::kOutOfRange);
  EXPECT_EQ(load<double>(plain), sc::TableStatus::kOk);
  EXPECT_EQ(load<float>(plain), sc::TableStatus::kOk);
}
