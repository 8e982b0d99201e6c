// The lookup grid builder (lookup_grid_builder.hpp) is a pure accelerator:
// a bin that names a cell (whole, split or rim) must name, for every point
// it can receive, the cell and the status flags of the exact lookup
// (locate_cell). Checked on sample points of every bin, for meshes with
// jitter, disabled and flagged cells, an S-curve margin and every scalar;
// and against the per-bin builder it replaced (support/reference_lookup_grid.hpp):
// the same grid in fixed point, in float/double the same but for a few bins.
// Its parts on their own: the half-line search of an edge's bins in a row
// and the bins a coordinate can reach, against testing every bin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "starcal/flight/runtime.hpp"
#include "support/reference_lookup_grid.hpp"
#include "support/runtime_scalars.hpp"
#include "support/synthetic_table.hpp"

namespace {

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

template <typename T>
using Table = sf::CoefficientTable<T, 12, 12>;

template <typename T>
typename Table<T>::Px to_px(double v) {
  if constexpr (Table<T>::Repr::kFixed) {
    return static_cast<std::int32_t>(v * 65536.0 + (v < 0 ? -0.5 : 0.5));
  } else {
    return static_cast<T>(v);
  }
}

/// Sample points of bin (bx, by): a 6 x 6 lattice including points within
/// a hair of the bin's edges.
template <typename T>
int check_bin(const Table<T>& t, int bx, int by) {
  using Tb = Table<T>;
  const double w = static_cast<double>(1 << t.grid_kx), h = static_cast<double>(1 << t.grid_ky);
  double lo_x = 0, lo_y = 0;
  if constexpr (Tb::Repr::kFixed) {
    lo_x = t.grid_lo_x / 65536.0;
    lo_y = t.grid_lo_y / 65536.0;
  } else {
    lo_x = static_cast<double>(t.grid_lo_x);
    lo_y = static_cast<double>(t.grid_lo_y);
  }
  const double fr[6] = {0.0, 1e-4, 0.31, 0.5, 0.77, 1.0 - 1e-4};
  int checked = 0;
  const std::uint32_t e = t.grid[by * t.grid_nx + bx];
  for (double fx : fr) {
    for (double fy : fr) {
      const auto x = to_px<T>(lo_x + (bx + fx) * w), y = to_px<T>(lo_y + (by + fy) * h);
      const std::uint32_t ci = sf::detail::grid_cell(t, e, x, y);
      if (ci == Tb::kGridSlow) continue;
      const sf::detail::CellHit hit = sf::detail::locate_cell(t, x, y);
      const std::uint32_t flags = (hit.extrapolated ? 1u : 0u) | (t.cell_flags[hit.cell_index] != 0u ? 2u : 0u);
      EXPECT_EQ(ci, static_cast<std::uint32_t>(hit.cell_index)) << "bin " << bx << "," << by << " entry " << e;
      EXPECT_EQ((e >> Tb::kGridStatusShift) & 3u, flags) << "bin " << bx << "," << by << " entry " << e;
      ++checked;
    }
  }
  return checked;
}

template <typename T>
void check_model(const st::SyntheticModel& m, sc::ScalarKind kind) {
  static Table<T> t, ref;
  const auto bytes = st::pack(m, kind);
  ASSERT_EQ(sf::decode_table(bytes.data(), bytes.size(), t), sc::TableStatus::kOk);
  int checked = 0;
  for (int by = 0; by < t.grid_ny; ++by) {
    for (int bx = 0; bx < t.grid_nx; ++bx) checked += check_bin(t, bx, by);
  }
  EXPECT_GT(checked, t.grid_nx * t.grid_ny * 20);
  ref = t;
  sf::reference_grid::build_lookup_grid(ref, t.scurve.bins != 0 ? sf::detail::kScurveGridMarginPx : 0);
  int differ = 0, fewer = 0;
  for (int k = 0; k < t.grid_nx * t.grid_ny; ++k) {
    differ += t.grid[k] != ref.grid[k] ? 1 : 0;
    fewer += (t.grid[k] == Table<T>::kGridSlow && ref.grid[k] != Table<T>::kGridSlow) ? 1 : 0;
  }
  if constexpr (Table<T>::Repr::kFixed) {
    EXPECT_EQ(differ, 0) << "fixed point: exact edge tests, the same grid";
  } else {
    EXPECT_LE(differ, t.grid_nx * t.grid_ny / 200) << differ << " bins differ from the per-bin builder";
    EXPECT_LE(fewer, t.grid_nx * t.grid_ny / 200);
  }
}

std::vector<st::SyntheticModel> models() {
  std::vector<st::SyntheticModel> out;
  out.push_back(st::default_model());
  for (std::uint32_t seed : {3u, 7u}) {
    st::MeshShape shape;
    shape.jitter = 4.0;
    shape.rotation = 0.05 * seed;
    out.push_back(st::make_model(10, 10, shape, seed));
  }
  st::SyntheticModel d = st::default_model(5u);
  d.flags[40] = sc::kCellDisabled;
  d.flags[41] = static_cast<std::uint8_t>(sc::kCellSynthesizedCorner | sc::kCellDisabled);
  d.flags[d.cells() - 1] = sc::kCellDisabled;
  d.flags[12] = sc::kCellSynthesizedCorner;
  out.push_back(d);
  st::RegularMesh r;
  r.nx = 7;
  r.ny = 6;
  r.flagged_cell = 8;
  out.push_back(st::regular_model(r));
  out.push_back(st::default_scurve_model());
  return out;
}

// The half-line search of the span builder against testing every bin: for
// any line and any guess (right, off by some bins, out of range, none).
TEST(LookupGrid, EdgeSpanIsEveryClearBinOfTheRowWhateverTheGuess) {
  std::mt19937_64 rng(11u);
  std::uniform_int_distribution<std::int64_t> coef(-(std::int64_t{1} << 40), std::int64_t{1} << 40);
  std::uniform_int_distribution<std::int32_t> pick(-3, 70);
  const std::int32_t nbx = 65;
  int partial = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    sf::detail::EdgeBins l{(coef(rng) >> (trial % 40)) * 64, (coef(rng) >> (trial % 23)) * 64, 0, 0};
    l.k_pos = coef(rng) * 64;
    l.k_neg = coef(rng) * 64;
    const std::int32_t by = pick(rng) & 63;
    for (int sign : {1, -1}) {
      const sf::detail::BinSpan guess = sf::detail::make_span(pick(rng), pick(rng));
      const bool have = (trial & 3) != 0;
      const sf::detail::BinSpan s = sign > 0 ? sf::detail::edge_span<1>(l, by, nbx, guess, have)
                                             : sf::detail::edge_span<-1>(l, by, nbx, guess, have);
      int clear = 0;
      for (std::int32_t bx = 0; bx < nbx; ++bx) {
        const bool in = bx >= s.lo && bx <= s.hi;
        ASSERT_EQ(in, sf::detail::bin_clear(l, sign, bx, by)) << "trial " << trial << " bin " << bx;
        clear += in ? 1 : 0;
      }
      partial += (clear > 0 && clear < nbx) ? 1 : 0;
    }
  }
  EXPECT_GT(partial, 400) << "the lines must cross the row often enough to test the search";
}

// The edge conversion's bit-level replacements for the library calls it
// used (a 64-bit conversion and frexp / ldexp are library calls on a 32-bit
// processor): the same value as the cast and as ldexp(1, p - frexp's
// exponent), over the whole range of magnitudes, signs and mantissas.
TEST(LookupGrid, TruncationFromTheBitsIsTheCast) {
  std::mt19937_64 rng(5u);
  std::uniform_int_distribution<int> ex(-1080, 61);
  std::uniform_real_distribution<double> mant(1.0, 2.0);
  std::vector<double> vs = {0.0, -0.0, 0.5, -0.5, 0.999999, -0.999999, 1.0, -1.0, 1.5, -2.5,
                            4503599627370495.5, 9007199254740993.0, std::ldexp(1.0, 62), -std::ldexp(1.0, 62),
                            std::ldexp(1.99999, 61), 5e-324, -5e-324, 2.2e-308};
  for (int k = 0; k < 200000; ++k) {
    const double v = std::ldexp(mant(rng), ex(rng));
    vs.push_back((k & 1) != 0 ? -v : v);
  }
  for (double v : vs) ASSERT_EQ(sf::detail::trunc_i64(v), static_cast<std::int64_t>(v)) << v;
}

TEST(LookupGrid, PowerOfTwoScaleFromTheBitsIsLdexpOfFrexp) {
  std::mt19937_64 rng(6u);
  std::uniform_int_distribution<int> ex(-1074, 1023);
  std::uniform_real_distribution<double> mant(1.0, 2.0);
  std::vector<double> mags = {1e-300, 1e300, 1.0, 0.75, 2.0, 5e-324, 2.2e-308, 1.7e308};
  for (int k = 0; k < 200000; ++k) mags.push_back(std::ldexp(mant(rng), ex(rng)));
  for (double m : mags) {
    for (std::int32_t p : {50, 0, -3}) {
      int fe = 0;
      static_cast<void>(std::frexp(m, &fe));
      ASSERT_EQ(sf::detail::pow2_scale_below(m, p), std::ldexp(1.0, p - fe)) << m << " p " << p;
    }
  }
}

// The bins a coordinate can reach: exactly the bins whose enlarged extent
// meets it (grid_coord), in every scalar.
template <typename T>
void check_bin_reach() {
  using Tb = Table<T>;
  using Px = typename Tb::Px;
  const std::int32_t k = 4, n = 65;
  const Px lo = to_px<T>(-0.5);
  const Px inv = Tb::Repr::kFixed ? Px{} : static_cast<Px>(1.0 / 16.0);
  for (double v = -80.0; v < 1120.0; v += 0.37 / 4) {
    const Px p = to_px<T>(v);
    const std::int32_t first = sf::detail::bin_reach<Tb>(lo, k, inv, n, p, false);
    const std::int32_t last = sf::detail::bin_reach<Tb>(lo, k, inv, n, p, true);
    std::int32_t exact_first = n + 1, exact_last = -2;
    for (std::int32_t b = -2; b <= n + 1; ++b) {
      const bool meets = !(sf::detail::grid_coord<Tb>(lo, k, b, -1) > p) && !(sf::detail::grid_coord<Tb>(lo, k, b + 1, 1) < p);
      if (meets && b < exact_first) exact_first = b;
      if (meets) exact_last = b;
    }
    if (exact_first > exact_last) {
      exact_first = v < 0 ? -2 : n + 1;  // beyond the grid: clamped
      exact_last = v < 0 ? -2 : n + 1;
    }
    EXPECT_EQ(first, exact_first) << v;
    EXPECT_EQ(last, exact_last) << v;
  }
}
TEST(LookupGrid, BinReachF64) { check_bin_reach<double>(); }
TEST(LookupGrid, BinReachF32) { check_bin_reach<float>(); }
TEST(LookupGrid, BinReachFixed) { check_bin_reach<sf::FixedPx>(); }

TEST(LookupGrid, EveryResolvedBinAgreesWithTheExactLookupF64) {
  for (const auto& m : models()) check_model<double>(m, sc::ScalarKind::kF64);
}
TEST(LookupGrid, EveryResolvedBinAgreesWithTheExactLookupF32) {
  for (const auto& m : models()) check_model<float>(m, sc::ScalarKind::kF32);
}
TEST(LookupGrid, EveryResolvedBinAgreesWithTheExactLookupFixed) {
  for (const auto& m : models()) check_model<sf::FixedPx>(m, sc::ScalarKind::kFixed);
}

}  // namespace

// The rim-rule counts of a whole axis (rim_axis: two forward pointers when
// the means ascend) against counting each bin anew (rim_count), over random
// means, ascending, with ties, and out of order, in double and fixed point.
template <typename Table>
void expect_rim_axis_is_rim_count(std::uint32_t seed) {
  using Px = typename Table::Px;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-40.0, 1100.0);
  constexpr std::int32_t cap = static_cast<std::int32_t>(Table::kMaxNx);
  constexpr std::int32_t bins = 65;
  int unsorted = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::int32_t last = static_cast<std::int32_t>(rng() % static_cast<std::uint32_t>(cap));  // 0..cap-1
    std::vector<double> m(cap);
    for (double& v : m) v = std::round(u(rng) * 4.0) / 4.0;  // quarter pixels: ties with the bin edges
    if (trial % 3 != 0) std::sort(m.begin() + 1, m.begin() + 1 + std::max(last, 0));
    if (trial % 5 == 1 && last >= 2) m[2] = m[1];  // a tie between means
    Px means[cap];
    for (std::int32_t k = 0; k < cap; ++k) means[k] = st::to_scalar<Px>(m[static_cast<std::size_t>(k)]);
    const Px lo = st::to_scalar<Px>(-0.5);
    const std::int32_t k = 4;
    std::int16_t a0[bins], a1[bins], al[bins];
    sf::detail::rim_axis<Table>(means, last, cap, lo, k, bins, a0, a1, al);
    for (std::int32_t b = 0; b < bins; ++b) {
      std::int16_t n0 = 0, n1 = 0, line = 0;
      sf::detail::rim_count<Table>(means, last, cap, sf::detail::grid_coord<Table>(lo, k, b, -1),
                                   sf::detail::grid_coord<Table>(lo, k, b + 1, 1), n0, n1, line);
      ASSERT_EQ(a0[b], n0) << "trial " << trial << " bin " << b;
      ASSERT_EQ(a1[b], n1) << "trial " << trial << " bin " << b;
      ASSERT_EQ(al[b], line) << "trial " << trial << " bin " << b;
    }
    bool ascending = true;
    for (std::int32_t q = 2; q <= std::min(last, cap - 2); ++q) ascending = ascending && !(m[q] < m[q - 1]);
    unsorted += ascending ? 0 : 1;
  }
  EXPECT_GT(unsorted, 50) << "both paths must be taken";
}

TEST(LookupGrid, RimCountsOfAnAxisAreThoseOfEachBin) {
  expect_rim_axis_is_rim_count<sf::CoefficientTable<double, 10, 10>>(3u);
  expect_rim_axis_is_rim_count<sf::CoefficientTable<float, 10, 10>>(4u);
  expect_rim_axis_is_rim_count<sf::CoefficientTable<sf::FixedPx, 10, 10>>(5u);
}
