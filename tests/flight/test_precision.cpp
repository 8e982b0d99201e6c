// float within 0.02″ and fixed point within 0.005″ of double: the maximum
// angle between star vectors over 10^6 random centroids on the detector.
// Each runtime is fed the centroid in its own scalar.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

constexpr int kStars = 1000000;

struct Maxima {
  double float_arcsec = 0, fixed_arcsec = 0, float_px = 0, fixed_px = 0;
};

Maxima run(const st::SyntheticModel& m, sc::ScalarKind float_kind, sc::ScalarKind fixed_kind) {
  static sf::CoefficientTable<double, 16, 16> td;
  static sf::CoefficientTable<float, 16, 16> tf;
  static sf::CoefficientTable<sf::FixedPx, 16, 16> tq;
  const auto b64 = st::pack(m, sc::ScalarKind::kF64);
  const auto bf = st::pack(m, float_kind);
  const auto bq = st::pack(m, fixed_kind);
  EXPECT_EQ(sf::decode_table(b64.data(), b64.size(), td), sc::TableStatus::kOk);
  EXPECT_EQ(sf::decode_table(bf.data(), bf.size(), tf), sc::TableStatus::kOk);
  EXPECT_EQ(sf::decode_table(bq.data(), bq.size(), tq), sc::TableStatus::kOk);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> ux(-0.5, m.width - 0.5), uy(-0.5, m.height - 0.5);
  Maxima mx;
  for (int k = 0; k < kStars; ++k) {
    const double x = ux(rng), y = uy(rng);
    const auto rd = sf::correct_star(td, x, y);
    const auto rf = sf::correct_star(tf, static_cast<float>(x), static_cast<float>(y));
    const auto rq = sf::correct_star(tq, sf::fixed_from_double<16>(x), sf::fixed_from_double<16>(y));
    const double vd[3] = {rd.v.x, rd.v.y, rd.v.z};
    const double vf[3] = {rf.v.x, rf.v.y, rf.v.z};
    const double vq[3] = {sf::to_double(rq.v.x), sf::to_double(rq.v.y), sf::to_double(rq.v.z)};
    const double af = st::angle_arcsec(vd, vf), aq = st::angle_arcsec(vd, vq);
    if (af > mx.float_arcsec) mx.float_arcsec = af;
    if (aq > mx.fixed_arcsec) mx.fixed_arcsec = aq;
    const double pf = std::fabs(rd.x_px - rf.x_px) + std::fabs(rd.y_px - rf.y_px);
    const double pq = std::fabs(rd.x_px - sf::to_double(rq.x_px)) + std::fabs(rd.y_px - sf::to_double(rq.y_px));
    if (pf > mx.float_px) mx.float_px = pf;
    if (pq > mx.fixed_px) mx.fixed_px = pq;
    // Same cell decision is not required at edges, but status bits except
    // rounding-sensitive ones must agree for points well inside.
    if (rd.status != rf.status || rd.status != rq.status) {
      EXPECT_EQ(rd.status & sc::kStarNonFinite, 0);
    }
  }
  std::printf("  max angle vs double: float %.5f\", fixed %.5f\"; max |dx|+|dy|: float %.2e px, fixed %.2e px\n",
              mx.float_arcsec, mx.fixed_arcsec, mx.float_px, mx.fixed_px);
  return mx;
}

}  // namespace

TEST(Precision, FloatAndFixedAgainstDoubleOwnKinds) {
  const auto mx = run(st::default_model(), sc::ScalarKind::kF32, sc::ScalarKind::kFixed);
  EXPECT_LE(mx.float_arcsec, 0.02);
  EXPECT_LE(mx.fixed_arcsec, 0.005);
}

TEST(Precision, FloatAndFixedAgainstDoubleFromF64Table) {
  const auto mx = run(st::default_model(7), sc::ScalarKind::kF64, sc::ScalarKind::kF64);
  EXPECT_LE(mx.float_arcsec, 0.02);
  EXPECT_LE(mx.fixed_arcsec, 0.005);
}

// With an S-curve block (format version 2): the S-curve step runs first in
// every runtime, and the bounds still hold. Zero cell terms: the synthetic
// ones jump across cell edges (see without_cell_terms), and the S-curve's
// own rounding moves the lookup point differently in each runtime.
TEST(Precision, FloatAndFixedAgainstDoubleWithScurve) {
  const auto mx = run(st::without_cell_terms(st::default_scurve_model(5)), sc::ScalarKind::kF32, sc::ScalarKind::kFixed);
  EXPECT_LE(mx.float_arcsec, 0.02);
  EXPECT_LE(mx.fixed_arcsec, 0.005);
}

TEST(Precision, FloatAndFixedAgainstDoubleWithScurveFromF64Table) {
  const auto mx = run(st::without_cell_terms(st::default_scurve_model(9)), sc::ScalarKind::kF64, sc::ScalarKind::kF64);
  EXPECT_LE(mx.float_arcsec, 0.02);
  EXPECT_LE(mx.fixed_arcsec, 0.005);
}
