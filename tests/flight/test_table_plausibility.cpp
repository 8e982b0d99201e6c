// The decoder's plausibility checks (flight/table_plausibility.hpp): tables
// whose values are each in range but whose correction no lens makes are
// refused by every runtime, the three runtimes (double, float, FixedPx) make
// the same load decision on every table, and on a loaded table the same
// status on every star, never status 0 without a finite unit vector.
// Tables come from the common encoder (synthetic_table.hpp); cheap enough
// for qemu-user (a few hundred small tables).
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "support/runtime_scalars.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"

namespace {

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

constexpr std::size_t kCap = 12;
using Limits = sf::TableRepr<sf::FixedPx>;  // the range every runtime accepts

struct Decisions {
  sc::TableStatus d, f, q;
};

struct Tables {
  std::unique_ptr<sf::CoefficientTable<double, kCap, kCap>> d = std::make_unique<sf::CoefficientTable<double, kCap, kCap>>();
  std::unique_ptr<sf::CoefficientTable<float, kCap, kCap>> f = std::make_unique<sf::CoefficientTable<float, kCap, kCap>>();
  std::unique_ptr<sf::CoefficientTable<sf::FixedPx, kCap, kCap>> q =
      std::make_unique<sf::CoefficientTable<sf::FixedPx, kCap, kCap>>();
  Decisions decide(const std::vector<std::uint8_t>& b) {
    return {sf::decode_table(b.data(), b.size(), *d), sf::decode_table(b.data(), b.size(), *f),
            sf::decode_table(b.data(), b.size(), *q)};
  }
};

/// A plain, valid model on a W x W detector: an nx x nx mesh over the central
/// 80 %, a gentle polynomial and cell terms.
st::SyntheticModel plain_model(std::uint16_t w, std::uint16_t n, std::uint32_t seed) {
  st::MeshShape shape;
  shape.spacing = 0.8 * w / (n - 1);
  shape.cx = shape.cy = 0.5 * (w - 1);
  shape.distortion = 2e-7 * (1024.0 / w) * (1024.0 / w);
  shape.skew = 1e-4 * 1024.0 / w;
  st::SyntheticModel m = st::make_model(n, n, shape, seed);
  m.width = m.height = w;
  m.f = 2.9 * w;
  m.x0 = m.centre_x = 0.5 * (w - 1) + 3.3;
  m.y0 = m.centre_y = 0.5 * (w - 1) - 2.7;
  m.inv_scale = 2.0 / w;
  return m;
}

bool unit_vector(double x, double y, double z) {
  const double n = x * x + y * y + z * z;
  return std::isfinite(n) && std::fabs(n - 1.0) < 1e-4;
}

}  // namespace

// The table of the adversarial report: 8192-px detector, 3 x 3 mesh, inv_cell
// 65536 and every cell term at its 512-px limit. Every value is in range;
// before these checks all three runtimes loaded it, the float one returned
// the zero vector with status 0 at (8183.8, 8183.8) and the double one a
// vector 90° off axis.
TEST(TablePlausibility, HugeCellTermsWithATinyCellAreRefusedByEveryRuntime) {
  st::SyntheticModel m = plain_model(static_cast<std::uint16_t>(Limits::kMaxDetector), 3, 5u);
  m.inv_cell = sf::FloatRepr<double>::kMaxMul;
  for (double& g : m.gx) g = static_cast<double>(Limits::kMaxCellCoef);
  for (double& g : m.gy) g = static_cast<double>(Limits::kMaxCellCoef);
  Tables t;
  for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const auto bytes = st::pack(m, kind);
    ASSERT_FALSE(bytes.empty());
    const Decisions s = t.decide(bytes);
    EXPECT_EQ(s.d, sc::TableStatus::kOutOfRange) << static_cast<int>(kind);
    EXPECT_EQ(s.f, sc::TableStatus::kOutOfRange) << static_cast<int>(kind);
    EXPECT_EQ(s.q, sc::TableStatus::kOutOfRange) << static_cast<int>(kind);
  }
}

// The polynomial at its ±256-px limit: fixed point clamps the total at
// 2048 px where double does not, and the two answered 24-32° apart, status 0.
TEST(TablePlausibility, PolynomialAtItsLimitIsRefusedByEveryRuntime) {
  for (double sign : {1.0, -1.0}) {
    st::SyntheticModel m = plain_model(1024, 6, 9u);
    for (int k = 0; k < 9; ++k) {
      m.rx[k] = sign * static_cast<double>(Limits::kMaxPolyCoef);
      m.ry[k] = (k % 2 == 0 ? -sign : sign) * static_cast<double>(Limits::kMaxPolyCoef);
    }
    Tables t;
    for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
      const Decisions s = t.decide(st::pack(m, kind));
      EXPECT_EQ(s.d, sc::TableStatus::kOutOfRange);
      EXPECT_EQ(s.f, sc::TableStatus::kOutOfRange);
      EXPECT_EQ(s.q, sc::TableStatus::kOutOfRange);
    }
  }
}

// The edge cases on which the runtimes decided differently: a denormal
// inv_cell (float flushes it to zero, double keeps it), f one ulp below its
// limit (float and Q16 round it up to the limit), nodes closer than float
// can tell apart. Each is refused by all three; the plain model by none.
TEST(TablePlausibility, EdgeCasesGetOneDecisionFromEveryRuntime) {
  struct Case {
    const char* what;
    void (*edit)(st::SyntheticModel&);
    sc::TableStatus expected;
  };
  const Case cases[] = {
      {"plain", [](st::SyntheticModel&) {}, sc::TableStatus::kOk},
      {"denormal inv_cell", [](st::SyntheticModel& m) { m.inv_cell = 4.9e-320; }, sc::TableStatus::kOutOfRange},
      {"f one ulp below 1.5 W", [](st::SyntheticModel& m) { m.f = std::nextafter(1.5 * m.width, 0.0); },
       sc::TableStatus::kOutOfRange},
      {"f at 1.5 W", [](st::SyntheticModel& m) { m.f = 1.5 * m.width; }, sc::TableStatus::kOk},
      {"f one ulp above 32767", [](st::SyntheticModel& m) { m.f = std::nextafter(static_cast<double>(Limits::kMaxStoredPx), 1e9); },
       sc::TableStatus::kOutOfRange},
      {"two nodes 1e-6 px apart",
       [](st::SyntheticModel& m) {
         m.node_x[1] = m.node_x[0] + 1e-6;
         m.node_y[1] = m.node_y[0] + 1e-6;
       },
       sc::TableStatus::kBadMesh},
      {"inv_cell 3x the spacing's", [](st::SyntheticModel& m) { m.inv_cell *= 3.0; }, sc::TableStatus::kOutOfRange},
      {"inv_cell a third of the spacing's", [](st::SyntheticModel& m) { m.inv_cell /= 3.0; },
       sc::TableStatus::kOutOfRange},
  };
  Tables t;
  for (const Case& c : cases) {
    st::SyntheticModel m = plain_model(1024, 6, 3u);
    c.edit(m);
    const auto bytes = st::pack(m, sc::ScalarKind::kF64);
    ASSERT_FALSE(bytes.empty()) << c.what;
    const Decisions s = t.decide(bytes);
    EXPECT_EQ(s.d, c.expected) << c.what;
    EXPECT_EQ(s.f, c.expected) << c.what;
    EXPECT_EQ(s.q, c.expected) << c.what;
  }
}

// Random crafted tables: every kind, values scaled across orders of
// magnitude around a valid model. One load decision from all three runtimes;
// on a loaded table, one status per star from all three, and no status 0
// without a finite unit vector.
TEST(TablePlausibility, CraftedTablesGetOneDecisionAndOneStatusPerStar) {
  std::mt19937 rng(20261217u);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto decade = [&](double lo, double hi) { return std::pow(10.0, lo + (hi - lo) * u(rng)); };
  const int kTables = 240;
  Tables t;
  int loaded = 0, refused = 0, stars = 0;
  double worst_q = 0.0, worst_f = 0.0;
  for (int n = 0; n < kTables; ++n) {
    const std::uint16_t w = n % 3 == 0 ? 8192 : (n % 3 == 1 ? 1024 : 256);
    st::SyntheticModel m = plain_model(w, static_cast<std::uint16_t>(3 + n % 8), static_cast<std::uint32_t>(n));
    const double poly = decade(-1.0, 2.7), cell = decade(-1.5, 2.8);
    for (int k = 0; k < 9; ++k) {
      m.rx[k] *= poly;
      m.ry[k] *= poly;
    }
    for (double& g : m.gx) g *= cell;
    for (double& g : m.gy) g *= cell;
    if (n % 4 == 1) m.inv_cell *= decade(-3.0, 5.0);
    if (n % 5 == 2) m.f = (1.4 + 0.2 * u(rng)) * w;
    if (n % 7 == 3) m.node_x[static_cast<std::size_t>(n) % m.node_x.size()] += m.inv_cell > 0 ? decade(-7, 2) : 0;
    const auto kind = static_cast<sc::ScalarKind>(1 + n % 3);
    const auto bytes = st::pack(m, kind);
    if (bytes.empty()) continue;  // not representable in this kind
    const Decisions s = t.decide(bytes);
    ASSERT_EQ(s.d, s.f) << "table " << n;
    ASSERT_EQ(s.d, s.q) << "table " << n;
    if (s.d != sc::TableStatus::kOk) {
      ++refused;
      continue;
    }
    ++loaded;
    for (int k = 0; k < 60; ++k) {
      // On the detector, and off it by up to half its size.
      const double x = (k < 40 ? u(rng) : -0.5 + 2.0 * u(rng)) * w - 0.5, y = (k < 40 ? u(rng) : -0.5 + 2.0 * u(rng)) * w - 0.5;
      const auto rd = sf::correct_star(*t.d, x, y);
      const auto rf = sf::correct_star(*t.f, static_cast<float>(x), static_cast<float>(y));
      const auto rq = sf::correct_star(*t.q, st::to_scalar<sf::FixedPx>(x), st::to_scalar<sf::FixedPx>(y));
      // Extrapolated / flagged-cell bits may differ within rounding of the
      // mesh border; the fault bits may not.
      constexpr unsigned kFault = sc::kStarOffDetector | sc::kStarNonFinite | sc::kStarNumericalFault;
      ASSERT_EQ(rd.status & kFault, rf.status & kFault) << "table " << n << " star " << x << ", " << y;
      ASSERT_EQ(rd.status & kFault, rq.status & kFault) << "table " << n << " star " << x << ", " << y;
      const double vd[3] = {rd.v.x, rd.v.y, rd.v.z};
      const double vf[3] = {rf.v.x, rf.v.y, rf.v.z};
      const double vq[3] = {sf::to_double(rq.v.x), sf::to_double(rq.v.y), sf::to_double(rq.v.z)};
      EXPECT_TRUE(unit_vector(vd[0], vd[1], vd[2]));
      EXPECT_TRUE(unit_vector(vf[0], vf[1], vf[2]));
      EXPECT_TRUE(unit_vector(vq[0], vq[1], vq[2]));
      // On the detector no clamp of the fixed-point range analysis acts, so
      // the three compute one function: equal up to rounding.
      if ((rd.status & sc::kStarOffDetector) == 0u) {
        ASSERT_LT(st::angle_arcsec(vd, vq), 0.05) << "table " << n << " star " << x << ", " << y;
        ASSERT_LT(st::angle_arcsec(vd, vf), 0.5) << "table " << n << " star " << x << ", " << y;
        worst_q = std::max(worst_q, st::angle_arcsec(vd, vq));
        worst_f = std::max(worst_f, st::angle_arcsec(vd, vf));
      }
      ++stars;
    }
  }
  std::printf("  crafted tables: %d loaded, %d refused, %d stars compared; on the detector, max angle to double:"
              " fixed %.4f\", float %.4f\"\n", loaded, refused, stars, worst_q, worst_f);
  EXPECT_GT(loaded, 20);
  EXPECT_GT(refused, 20);
}

// The cap leaves room for real lenses: the synthetic models of the other
// flight tests use a small fraction of it.
TEST(TablePlausibility, PlainModelsUseLittleOfTheCorrectionCap) {
  for (int wi : {256, 1024, 8192}) {
    const auto w = static_cast<std::uint16_t>(wi);
    const st::SyntheticModel m = plain_model(w, 8, 7u);
    const auto bytes = st::pack(m, sc::ScalarKind::kF64);
    sc::TableHeader h;
    ASSERT_EQ(sc::parse_table_header(bytes.data(), bytes.size(), h), sc::TableStatus::kOk);
    const sf::detail::plausibility::StoredTable v{bytes.data(), &h};
    std::int64_t bx = 0, by = 0;
    ASSERT_EQ(sf::detail::plausibility::correction_bound(v, bx, by), sc::TableStatus::kOk);
    const double cap = w / static_cast<double>(sf::detail::premise::kCorrectionLensDivisor);
    std::printf("  W = %u: correction bound %.2f, %.2f px (cap %.0f px)\n", w, std::ldexp(bx, -20), std::ldexp(by, -20),
                cap);
    EXPECT_LT(std::ldexp(std::max(bx, by), -20), cap);
  }
}
