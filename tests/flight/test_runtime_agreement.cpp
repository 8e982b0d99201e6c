// The three runtimes (double, float, FixedPx) on tables at the edges of the
// load limits: one load decision from all three (decided in integers on the
// stored numbers), the same temperature-outside bit at the exact ends of the
// usable range, the S-curve's phase slope bounded at load, and float and
// fixed point within their bounds of double on every S-curve table that
// loads. Cases found by the differential fuzz target
// (tests/fuzz/fuzz_table_diff.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_scurve_block.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/fixed_point_bound.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"
#include "support/runtime_scalars.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

using Bytes = std::vector<std::uint8_t>;

template <typename S>
sf::CoefficientTable<S, 16, 16>& slot() {
  static sf::CoefficientTable<S, 16, 16> t;
  return t;
}

struct Decisions {
  sc::TableStatus d, f, q;
};

Decisions load_three(const Bytes& b) {
  return {sf::decode_table(b.data(), b.size(), slot<double>()), sf::decode_table(b.data(), b.size(), slot<float>()),
          sf::decode_table(b.data(), b.size(), slot<sf::FixedPx>())};
}

#define EXPECT_ONE_DECISION(bytes, what)                                        \
  do {                                                                          \
    const Decisions dd = load_three(bytes);                                     \
    EXPECT_EQ(dd.d, dd.f) << (what) << ": double and float decide differently"; \
    EXPECT_EQ(dd.d, dd.q) << (what) << ": double and fixed decide differently"; \
  } while (0)

/// The payload of block `tag` of a version-2 table (nullptr if none).
std::uint8_t* payload(Bytes& b, sc::BlockTag tag) {
  const auto g = sc::table_geometry(b[sc::hdr::kWidth], sc::get_u16(b.data() + sc::hdr::kNx),
                                    sc::get_u16(b.data() + sc::hdr::kNy));
  sc::BlockList list;
  if (sc::parse_table_blocks(b.data(), g.body_end, b.size() - 4u, list) != sc::TableStatus::kOk) return nullptr;
  const sc::BlockRef* r = list.find(tag);
  return r == nullptr ? nullptr : b.data() + r->payload_offset;
}

/// The f64 S-curve table with scalar k of its S-curve block set to v.
Bytes scurve_with(std::size_t k, double v, const st::SyntheticModel& m = st::default_scurve_model()) {
  Bytes b = st::pack(m, sc::ScalarKind::kF64);
  std::uint8_t* p = payload(b, sc::BlockTag::kScurve);
  if (p == nullptr) return Bytes{};
  sc::put_f64(p + sc::scb::kScalars + 8u * k, v);
  st::reseal(b);
  return b;
}

template <typename S>
S scalar(double v) {
  return starcal::testing::to_scalar<S>(v);
}

}  // namespace

// inv_scale far below what the fixed-point runtime can shift (and, at 1e-50,
// below float's range): loaded by double (and float) before, refused by
// FixedPx; now refused by all three.
TEST(RuntimeAgreement, TinyInvScaleGetsOneDecision) {
  for (double v : {1e-14, 1e-20, 1e-50, 100000.0}) {
    Bytes b = st::pack(st::default_model(), sc::ScalarKind::kF64);
    sc::put_f64(b.data() + sc::kHeaderSize + 8u * sc::sc::kInvScale, v);
    st::reseal(b);
    EXPECT_ONE_DECISION(b, v);
  }
}

// inv_cell beyond either end of the fixed-point runtime's shift range on a
// table whose mesh is also folded: bad_mesh from some runtimes, out_of_range
// from others before; now out_of_range from all three (found by
// fuzz_table_diff).
TEST(RuntimeAgreement, InvCellAtEitherEndGetsOneDecision) {
  for (double v : {1e-15, 5.9e-39, 1e9}) {
    st::SyntheticModel m = st::default_model();
    std::swap(m.node_x[11], m.node_x[12]);  // a folded cell
    Bytes b = st::pack_beyond_limits(m, sc::ScalarKind::kF64);
    ASSERT_FALSE(b.empty());
    sc::put_f64(b.data() + sc::kHeaderSize + 8u * sc::sc::kInvCell, v);
    st::reseal(b);
    EXPECT_ONE_DECISION(b, v);
    if (v < 1e-10 || v > 1e8) {
      EXPECT_EQ(load_three(b).d, sc::TableStatus::kOutOfRange) << v;
    }
  }
}

// S-curve blocks on the edges of its limits, each decided differently by the
// double check and the integer one before.
TEST(RuntimeAgreement, ScurveEdgeTablesGetOneDecision) {
  namespace scb = sc::scb;
  const double W = 1024.0, kTiny = std::ldexp(1.0, -30);
  EXPECT_ONE_DECISION(scurve_with(scb::kInvRadius2, 9.5e-13), "inv_radius2 between 2^-40 and 1e-12");
  EXPECT_ONE_DECISION(scurve_with(scb::kInvRadius2, 9.1e-13), "inv_radius2 just above 2^-40");
  EXPECT_ONE_DECISION(scurve_with(scb::kCentreX, 1.25 * W + kTiny), "centre just beyond 1.25 W");
  EXPECT_ONE_DECISION(scurve_with(scb::kCentreX, -0.25 * W - kTiny), "centre just below -W/4");
  EXPECT_ONE_DECISION(scurve_with(scb::kCentreY, 1.25 * W + kTiny), "centre y just beyond 1.25 H");
  // Every x base at one pixel and a hair, slopes zero: a correction bound
  // above 1 px in double, exactly 1 px in Q30.
  st::SyntheticModel m = st::default_scurve_model();
  for (std::size_t k = 0; k < m.scurve.bins; ++k) {
    m.scurve.x_base[k] = 0.5;
    m.scurve.x_slope[k] = 0.0;
  }
  Bytes b = st::pack(m, sc::ScalarKind::kF64);
  ASSERT_FALSE(b.empty());
  std::uint8_t* p = payload(b, sc::BlockTag::kScurve);
  ASSERT_NE(p, nullptr);
  for (std::size_t k = 0; k < m.scurve.bins; ++k) sc::put_f64(p + scb::kScalars + 8u * (scb::kTables + k), 1.0 + std::ldexp(1.0, -40));
  st::reseal(b);
  EXPECT_ONE_DECISION(b, "bases one pixel and 2^-40");
  // The largest rho2 just above 16 by less than Q26 resolves.
  const double corner2 = 2.0 * 512.0 * 512.0;  // centre (511.5, 511.5): every corner 512 px away on each axis
  st::SyntheticModel mc = st::default_scurve_model();
  mc.scurve.centre_x_px = mc.scurve.centre_y_px = 511.5;
  for (std::size_t k = 0; k < mc.scurve.bins; ++k) mc.scurve.x_slope[k] = mc.scurve.y_slope[k] = 0.0;
  const Bytes c = st::pack(mc, sc::ScalarKind::kF64);
  ASSERT_FALSE(c.empty());
  Bytes e = c;
  sc::put_f64(payload(e, sc::BlockTag::kScurve) + scb::kScalars + 8u * scb::kInvRadius2,
              16.0 / corner2 * (1.0 + 1e-12));
  st::reseal(e);
  EXPECT_ONE_DECISION(e, "max rho2 a hair above 16");
}

namespace {

/// A 64-bin S-curve on x alone, bases alternating +a, -a (phase slope 128·a
/// px/px), slopes `b` alternating likewise (field term), y zero; f at its
/// smallest (1.5·max(W, H): the most arcseconds per pixel).
st::SyntheticModel alternating_scurve(double a, double b = 0.0) {
  st::SyntheticModel m = st::without_cell_terms(st::default_scurve_model());
  m.f = 1536.0;
  m.scurve.bins = 64;
  for (std::size_t k = 0; k < 64u; ++k) {
    m.scurve.x_base[k] = (k % 2u == 0u) ? a : -a;
    m.scurve.x_slope[k] = (k % 2u == 0u) ? b : -b;
    m.scurve.y_base[k] = m.scurve.y_slope[k] = 0.0;
  }
  return m;
}

/// Every runtime's decision on model m packed in every stored kind.
void expect_decision_in_every_kind(const st::SyntheticModel& m, sc::TableStatus want, const char* what) {
  for (sc::ScalarKind kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const Bytes b = st::pack(m, kind);
    ASSERT_FALSE(b.empty()) << what;
    const Decisions d = load_three(b);
    EXPECT_EQ(d.d, want) << what << ", double, kind " << int(kind);
    EXPECT_EQ(d.f, want) << what << ", float, kind " << int(kind);
    EXPECT_EQ(d.q, want) << what << ", fixed, kind " << int(kind);
    if (want == sc::TableStatus::kOk && d.d == want && d.f == want && d.q == want) {
      EXPECT_EQ(slot<double>().info.scurve_phase_slope_q8, slot<float>().info.scurve_phase_slope_q8) << what;
      EXPECT_EQ(slot<double>().info.scurve_phase_slope_q8, slot<sf::FixedPx>().info.scurve_phase_slope_q8) << what;
    }
  }
}

}  // namespace

// Within every other limit of the S-curve block, bases of ±0.5 px
// alternating over 64 bins (64 px of correction per px of centroid) loaded
// with status 0, and float and double then differed by 1.33″. Refused now,
// by every runtime, whatever the stored kind.
TEST(RuntimeAgreement, SteepScurveIsRefusedByEveryRuntime) {
  expect_decision_in_every_kind(alternating_scurve(0.5), sc::TableStatus::kOutOfRange, "64 px/px");
  // The same through the field term alone: no phase slope on axis, 25.6 px/px
  // at the largest rho2 (slopes alternating, |slope|·max rho2 = 0.2 px).
  const st::SyntheticModel m = alternating_scurve(0.0);
  const double r2 = sc::scurve_max_rho2(m.scurve, m.width, m.height);
  expect_decision_in_every_kind(alternating_scurve(0.0, 0.2 / r2), sc::TableStatus::kOutOfRange, "25.6 px/px far out");
  expect_decision_in_every_kind(alternating_scurve(0.0, 0.1 / r2), sc::TableStatus::kOk, "12.8 px/px far out");
}

namespace {

/// The largest angles (arcsec) over centroids on the detector of one loaded
/// S-curve table: float on float(x) and fixed point on Q16(x) against double
/// on the same rounded centroid (the runtimes' own arithmetic), and float on
/// float(x) against double on x (with the input's rounding).
struct AgreementMaxima {
  double float_same_input = 0.0, fixed_same_input = 0.0, float_unrounded = 0.0;
};

void compare_on_centroids(std::mt19937_64& rng, int stars, AgreementMaxima& mx) {
  const double W = slot<double>().info.detector_width, H = slot<double>().info.detector_height;
  std::uniform_real_distribution<double> ux(-0.5, W - 0.5), uy(-0.5, H - 0.5);
  for (int k = 0; k < stars; ++k) {
    double x = ux(rng), y = uy(rng);
    if (k % 5 == 0) x = std::floor(x) + (k % 2 == 0 ? 1e-7 : -1e-7);  // at the phase's wrap
    if (k % 7 == 0) y = std::floor(y) + 0.5;
    if (!(x >= -0.5 && x < W - 0.5 && y >= -0.5 && y < H - 0.5)) continue;
    const float xf = static_cast<float>(x), yf = static_cast<float>(y);
    const sf::FixedPx xq = sf::fixed_from_double<16>(x), yq = sf::fixed_from_double<16>(y);
    const auto rd = sf::correct_star(slot<double>(), x, y);
    const auto rdf = sf::correct_star(slot<double>(), static_cast<double>(xf), static_cast<double>(yf));
    const auto rdq = sf::correct_star(slot<double>(), sf::to_double(xq), sf::to_double(yq));
    const auto rf = sf::correct_star(slot<float>(), xf, yf);
    const auto rq = sf::correct_star(slot<sf::FixedPx>(), xq, yq);
    ASSERT_EQ(rdf.status, rf.status) << x << ", " << y;
    ASSERT_EQ(rdq.status, rq.status) << x << ", " << y;
    if (rd.status != 0u) continue;
    const double vd[3] = {rd.v.x, rd.v.y, rd.v.z}, vdf[3] = {rdf.v.x, rdf.v.y, rdf.v.z};
    const double vdq[3] = {rdq.v.x, rdq.v.y, rdq.v.z}, vf[3] = {rf.v.x, rf.v.y, rf.v.z};
    const double vq[3] = {sf::to_double(rq.v.x), sf::to_double(rq.v.y), sf::to_double(rq.v.z)};
    mx.float_same_input = std::fmax(mx.float_same_input, st::angle_arcsec(vdf, vf));
    mx.fixed_same_input = std::fmax(mx.fixed_same_input, st::angle_arcsec(vdq, vq));
    mx.float_unrounded = std::fmax(mx.float_unrounded, st::angle_arcsec(vd, vf));
  }
}

}  // namespace

// At the limit: bases of ±1/8 px over 64 bins make exactly 16 px/px and load
// in every runtime (the table's phase slope 16 in Q8); 2^-23 px more on
// every base (exact in every stored kind) is beyond it and refused by every
// runtime, and so is 2^-30 px more in an f64 table (beyond it in Q30).
TEST(RuntimeAgreement, ScurveAtThePhaseSlopeLimitGetsOneDecision) {
  ASSERT_EQ(sc::kScurveMaxPhaseSlope, 16.0);
  const st::SyntheticModel at = alternating_scurve(0.125);
  EXPECT_EQ(sc::scurve_phase_slope(at.scurve, at.width, at.height), 16.0);
  expect_decision_in_every_kind(at, sc::TableStatus::kOk, "16 px/px");
  EXPECT_EQ(slot<double>().info.scurve_phase_slope_q8, 16u * 256u);
  expect_decision_in_every_kind(alternating_scurve(0.125 + std::ldexp(1.0, -23)), sc::TableStatus::kOutOfRange,
                                "16 px/px and 2^-17");
  const Bytes hair = st::pack(alternating_scurve(0.125 + std::ldexp(1.0, -30)), sc::ScalarKind::kF64);
  const Decisions d = load_three(hair);
  EXPECT_EQ(d.d, sc::TableStatus::kOutOfRange);
  EXPECT_EQ(d.f, sc::TableStatus::kOutOfRange);
  EXPECT_EQ(d.q, sc::TableStatus::kOutOfRange);
  expect_decision_in_every_kind(alternating_scurve(15.9 / 128.0), sc::TableStatus::kOk, "15.9 px/px");
  EXPECT_EQ(slot<double>().info.scurve_phase_slope_q8, static_cast<std::uint16_t>(std::ceil(15.9 * 256.0)));
  // Just below the limit, loaded from the f64 table in every runtime: float
  // and fixed point within their bounds of double on the same centroid.
  ASSERT_EQ(load_three(st::pack(alternating_scurve(15.9 / 128.0), sc::ScalarKind::kF64)).q, sc::TableStatus::kOk);
  std::mt19937_64 rng(16);
  AgreementMaxima mx;
  compare_on_centroids(rng, 20000, mx);
  EXPECT_LE(mx.float_same_input, 0.02);
  EXPECT_LE(mx.fixed_same_input, 0.005);
  std::printf("  at 15.9 px/px: float %.5f\", fixed %.5f\" from double on the same centroid; float %.5f\" from "
              "double on the unrounded one\n",
              mx.float_same_input, mx.fixed_same_input, mx.float_unrounded);
}


// Property: over random S-curve tables (bins 4..64, random bases and field
// slopes scaled to a phase slope between half the limit and the limit), f at
// its smallest (1.5·max(W, H)), on every table that loads: float within
// 0.02″ and fixed point within 0.005″ of double on the same rounded
// centroid, and float within 0.02″ plus centroid_rounding_arcsec of the
// table's phase slope of double on the unrounded centroid. The three
// runtimes decide alike on every table.
TEST(RuntimeAgreement, FloatAndFixedWithinTheirBoundsOnEveryScurveTableThatLoads) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0), share(0.5, 1.0);
  std::uniform_int_distribution<int> nbins(4, 64);
  int loaded = 0, refused = 0;
  AgreementMaxima worst;
  double worst_excess = -1.0, steepest = 0.0;
  for (int table = 0; table < 300; ++table) {
    st::SyntheticModel m = st::without_cell_terms(st::default_scurve_model(static_cast<std::uint32_t>(table)));
    m.f = 1536.0;
    m.scurve.bins = static_cast<std::uint16_t>(nbins(rng));
    const double field = std::pow(10.0, -2.0 + 2.0 * share(rng));  // field slopes relative to the bases
    for (std::size_t k = 0; k < m.scurve.bins; ++k) {
      m.scurve.x_base[k] = u(rng);
      m.scurve.y_base[k] = u(rng);
      m.scurve.x_slope[k] = field * u(rng);
      m.scurve.y_slope[k] = field * u(rng);
    }
    // Scaled to a phase slope of `share` of the limit (a hair below: the
    // double scaling may round up).
    const double target = sc::kScurveMaxPhaseSlope * share(rng) * (1.0 - 1e-9);
    const double scale = target / sc::scurve_phase_slope(m.scurve, m.width, m.height);
    for (auto* t : {&m.scurve.x_base, &m.scurve.y_base, &m.scurve.x_slope, &m.scurve.y_slope}) {
      for (double& v : *t) v *= scale;
    }
    const Bytes b = st::pack(m, sc::ScalarKind::kF64);
    ASSERT_FALSE(b.empty()) << table;
    const Decisions d = load_three(b);
    ASSERT_EQ(d.d, d.f) << table;
    ASSERT_EQ(d.d, d.q) << table;
    if (d.d != sc::TableStatus::kOk) {  // a correction beyond a pixel (few bins, steep)
      EXPECT_EQ(d.d, sc::TableStatus::kOutOfRange) << table;
      ++refused;
      continue;
    }
    ++loaded;
    AgreementMaxima mx;
    compare_on_centroids(rng, 3000, mx);
    ASSERT_LE(mx.float_same_input, 0.02) << "table " << table;
    ASSERT_LE(mx.fixed_same_input, 0.005) << "table " << table;
    const double s = slot<double>().info.scurve_phase_slope_q8 / 256.0;
    const double rounding = sc::centroid_rounding_arcsec(sc::float_centroid_half_step_px(m.width, m.height), s, m.f);
    ASSERT_LE(mx.float_unrounded, 0.02 + rounding) << "table " << table << ", phase slope " << s;
    worst.float_same_input = std::fmax(worst.float_same_input, mx.float_same_input);
    worst.fixed_same_input = std::fmax(worst.fixed_same_input, mx.fixed_same_input);
    worst.float_unrounded = std::fmax(worst.float_unrounded, mx.float_unrounded);
    worst_excess = std::fmax(worst_excess, mx.float_unrounded - rounding);
    steepest = std::fmax(steepest, s);
  }
  std::printf("  S-curve tables: %d loaded, %d refused, steepest %.3f px/px; largest angle to double on the same "
              "input: float %.5f\", fixed %.5f\"; float to double on the unrounded centroid %.5f\" (at most %.5f\" "
              "beyond the rounding term)\n",
              loaded, refused, steepest, worst.float_same_input, worst.fixed_same_input, worst.float_unrounded,
              worst_excess);
  EXPECT_GE(loaded, 150);
  EXPECT_GE(steepest, 15.0);
}

// Property: over random tables whose cell terms reach tens of pixels (meshes
// of 2 x 2 to 10 x 10 nodes over the detector, every cell coefficient up to
// `amp` px, amp from 1 to 60), f at its smallest (1.5·max(W, H)), on every
// table that loads: fixed point within its bound of double on the same Q16
// centroid, kFixedArithmeticArcsec plus the table's cell-term rounding over f
// (fixed_point_bound.hpp). The constant alone is not a bound on such tables:
// the largest measured angle is above it, and the test says so.
TEST(RuntimeAgreement, FixedWithinItsDerivedBoundOnTablesWithLargeCellTerms) {
  std::mt19937_64 rng(2027);
  std::uniform_real_distribution<double> u(-1.0, 1.0), amp_of(0.0, 1.0);
  std::uniform_int_distribution<int> nodes(2, 10);
  int loaded = 0, refused = 0;
  double worst = 0.0, worst_ratio = 0.0;
  for (int table = 0; table < 240; ++table) {
    const int n = nodes(rng);
    st::MeshShape shape;
    shape.spacing = 1100.0 / (n - 1);
    shape.jitter = 0.05 * shape.spacing;
    st::SyntheticModel m = st::make_model(static_cast<std::uint16_t>(n), static_cast<std::uint16_t>(n), shape,
                                          static_cast<std::uint32_t>(table));
    m.f = 1536.0;
    const double amp = 1.0 + 59.0 * amp_of(rng) * amp_of(rng);
    for (double& g : m.gx) g = amp * u(rng);
    for (double& g : m.gy) g = amp * u(rng);
    const Bytes b = st::pack(m, sc::ScalarKind::kF64);
    ASSERT_FALSE(b.empty()) << table;
    const Decisions d = load_three(b);
    ASSERT_EQ(d.d, d.q) << table;
    if (d.d != sc::TableStatus::kOk) {  // a cell term beyond the correction cap
      EXPECT_EQ(d.d, sc::TableStatus::kOutOfRange) << table;
      ++refused;
      continue;
    }
    ++loaded;
    const double cell_px = sf::fixed_cell_rounding_px(b.data(), b.size());
    ASSERT_GE(cell_px, 0.0) << table;
    const double bound = sf::fixed_arithmetic_bound_arcsec(cell_px, m.f);
    AgreementMaxima mx;
    compare_on_centroids(rng, 1500, mx);
    ASSERT_LE(mx.fixed_same_input, bound) << "table " << table << ", cell coefficients up to " << amp << " px";
    worst = std::fmax(worst, mx.fixed_same_input);
    worst_ratio = std::fmax(worst_ratio, mx.fixed_same_input / bound);
  }
  std::printf("  large cell terms: %d loaded, %d refused; fixed to double on the same centroid at most %.5f\", "
              "at most %.3f of its bound\n",
              loaded, refused, worst, worst_ratio);
  EXPECT_GE(loaded, 100);
  EXPECT_GT(worst, sf::kFixedArithmeticArcsec) << "no table here needs the cell-term part of the bound";
}

// The outside-calibration bit at the exact ends of the usable range: a
// range end not representable in float (here above 256 °C) was rounded to
// the nearest float, so a float temperature one float step inside the end
// (exact in Q16 and double as well) was flagged by one runtime and not by
// another.
TEST(RuntimeAgreement, TemperatureOutsideBitAgreesAtTheExactEnds) {
  st::SyntheticModel m = st::default_thermal_model();
  m.thermal.reference_c = 800.0;
  m.thermal.lo_c = 760.0;
  // Upper end hi_c + 5 whose Q16 value is 3 mod 4 (float's step here is 4
  // Q16 units): float's nearest rounding goes up, outside the range.
  double hi = 840.3;
  for (int k = 0; k < 8; ++k) {
    const double q = std::round((hi + 5.0) * 65536.0);
    if (std::fmod(q, 4.0) == 3.0) break;
    hi += 1.0 / 65536.0;
  }
  m.thermal.hi_c = std::round(hi * 65536.0) / 65536.0;
  double lo = 760.3;  // lower end: 1 mod 4, float's nearest rounds down
  for (int k = 0; k < 8; ++k) {
    const double q = std::round((lo - 5.0) * 65536.0);
    if (std::fmod(q, 4.0) == 1.0) break;
    lo += 1.0 / 65536.0;
  }
  m.thermal.lo_c = std::round(lo * 65536.0) / 65536.0;
  for (sc::ScalarKind kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const Bytes b = st::pack(m, kind);
    ASSERT_FALSE(b.empty());
    const Decisions d = load_three(b);
    ASSERT_EQ(d.d, sc::TableStatus::kOk);
    ASSERT_EQ(d.f, sc::TableStatus::kOk);
    ASSERT_EQ(d.q, sc::TableStatus::kOk);
    const double ends[2] = {slot<sf::FixedPx>().thermal.lo / 65536.0, slot<sf::FixedPx>().thermal.hi / 65536.0};
    for (double end : ends) {
      const float near = static_cast<float>(end);
      for (float t : {std::nextafter(near, -1e9f), near, std::nextafter(near, 1e9f)}) {
        const double td = static_cast<double>(t);
        ASSERT_EQ(td * 65536.0, std::round(td * 65536.0)) << "exact in Q16";
        sf::FrameOptics<double> od;
        sf::FrameOptics<float> of;
        sf::FrameOptics<sf::FixedPx> oq;
        ASSERT_EQ(sf::optics_at(slot<double>(), td, od), sc::TableStatus::kOk);
        ASSERT_EQ(sf::optics_at(slot<float>(), t, of), sc::TableStatus::kOk);
        ASSERT_EQ(sf::optics_at(slot<sf::FixedPx>(), scalar<sf::FixedPx>(td), oq), sc::TableStatus::kOk);
        EXPECT_EQ(od.status, oq.status) << "double vs fixed at " << td << " (end " << end << ")";
        EXPECT_EQ(of.status, oq.status) << "float vs fixed at " << td << " (end " << end << ")";
      }
    }
  }
}

namespace {

template <typename S>
void vector_of(const sf::CoefficientTable<S, 16, 16>& t, double x, double y, double v[3], std::uint32_t& status) {
  const auto r = sf::correct_star(t, scalar<S>(x), scalar<S>(y));
  auto d = [](auto c) {
    if constexpr (std::is_same<S, sf::FixedPx>::value) {
      return sf::to_double(c);
    } else {
      return static_cast<double>(c);
    }
  };
  v[0] = d(r.v.x);
  v[1] = d(r.v.y);
  v[2] = d(r.v.z);
  status = r.status;
}

double arcsec_between(const double a[3], const double b[3]) {
  const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) *
         206264.80624709636;
}

/// The regular 5 x 5 mesh with the bottom-right cell's corner at B = (4, 0)
/// a straight angle in Q16 but not in double or float: A = (3, 0) and B on
/// y = 12 px, D = (4, 1) pulled down to 40 px beyond B on that line and
/// `offset` px above it (2^-20 px: exact in double and in float at 12 px,
/// below half a Q16 step). D stays a convex corner of the cell above.
st::SyntheticModel straight_corner_model(double offset) {
  st::SyntheticModel m = st::regular_model(st::RegularMesh{});
  const std::size_t a = 3, b = 4, d = 4 + m.nx;
  m.node_y[a] = m.node_y[b] = 12.0;
  m.node_x[d] = m.node_x[b] + 40.0;
  m.node_y[d] = 12.0 + offset;
  return m;
}

/// The table of m with inv_cell v, packed in `kind` (folded meshes included).
Bytes with_inv_cell(const st::SyntheticModel& m, sc::ScalarKind kind, double v) {
  st::SyntheticModel c = m;
  c.inv_cell = v;
  return st::pack_beyond_limits(c, kind);
}

}  // namespace

// A table whose normalisation maps the detector inside ±1.5 but the clamp box
// around it (a quarter of the detector beyond each edge) beyond: the
// fixed-point corrector clamps the normalised coordinates to ±1.5, double and
// float did not, so an off-detector star 60 px left of the detector got
// vectors 50″ apart with the same status bits (found by fuzz_table_diff on a
// 2 × 2 mesh). Every runtime now clamps such a star into the box narrowed to
// the ±1.5 zone, and the vectors agree off the detector as on it.
TEST(RuntimeAgreement, OffDetectorStarsGetOneVectorWhereTheBoxExceedsTheNormalisation) {
  st::RegularMesh r;
  st::SyntheticModel m = st::regular_model(r);
  m.inv_scale = 2.9 / 1024.0;  // the detector's far corner at |x - centre|·inv_scale = 1.46
  const Bytes b = st::pack(m, sc::ScalarKind::kF64);
  ASSERT_FALSE(b.empty());
  const Decisions dd = load_three(b);
  ASSERT_EQ(dd.d, sc::TableStatus::kOk);
  ASSERT_EQ(dd.f, sc::TableStatus::kOk);
  ASSERT_EQ(dd.q, sc::TableStatus::kOk);
  double worst_fixed = 0.0, worst_float = 0.0;
  int off = 0;
  for (int k = 0; k <= 64; ++k) {
    const double s = -256.0 + 1536.0 * k / 64.0;  // across the whole box, on a 2^-8 px grid
    for (const auto& [x, y] : {std::pair{s, 300.0}, std::pair{300.0, s}, std::pair{s, s}}) {
      double vd[3], vf[3], vq[3];
      std::uint32_t sd = 0, sfl = 0, sq = 0;
      vector_of(slot<double>(), x, y, vd, sd);
      vector_of(slot<float>(), x, y, vf, sfl);
      vector_of(slot<sf::FixedPx>(), x, y, vq, sq);
      EXPECT_EQ(sd, sfl) << x << ", " << y;
      EXPECT_EQ(sd, sq) << x << ", " << y;
      off += (sd & sc::kStarOffDetector) != 0 ? 1 : 0;
      worst_fixed = std::max(worst_fixed, arcsec_between(vd, vq));
      worst_float = std::max(worst_float, arcsec_between(vd, vf));
    }
  }
  EXPECT_GT(off, 50);  // the probes do reach the box beyond the detector
  EXPECT_LE(worst_fixed, 0.005);
  EXPECT_LE(worst_float, 0.02);
}

// A cell corner within Q16 rounding of a straight angle (strictly convex in
// double and float, straight for the fixed-point runtime's Q16 nodes): each
// runtime decided the convexity on its own rounded nodes, so the table
// loaded in double and float and was refused (bad_mesh) in fixed point;
// with an absurd inv_cell (1.64e6 per px, found so by fuzz_table_diff) the
// floating runtimes went on to the plausibility check's out_of_range. Now
// decided once on the stored nodes in Q16: bad_mesh from all three.
TEST(RuntimeAgreement, CornerStraightWithinRoundingGetsOneDecision) {
  const double offset = std::ldexp(1.0, -20);
  const st::SyntheticModel m = straight_corner_model(offset);
  for (double v : {m.inv_cell, 1.64e6}) {
    const Bytes b = with_inv_cell(m, sc::ScalarKind::kF64, v);
    ASSERT_FALSE(b.empty());
    EXPECT_ONE_DECISION(b, v);
    EXPECT_EQ(load_three(b).d, sc::TableStatus::kBadMesh) << v;
  }
  // The same mesh with the corner a Q16 step (2^-16 px) convex loads
  // everywhere: the refusal above is the straight corner's.
  const Bytes ok = with_inv_cell(straight_corner_model(std::ldexp(1.0, -16)), sc::ScalarKind::kF64, m.inv_cell);
  const Decisions d = load_three(ok);
  EXPECT_EQ(d.d, sc::TableStatus::kOk);
  EXPECT_EQ(d.f, sc::TableStatus::kOk);
  EXPECT_EQ(d.q, sc::TableStatus::kOk);
}

// inv_cell at both ends of its accepted range (the fixed-point runtime's
// shift range: [2^-36, 2^26) per px) and just beyond them, over the decades
// around the fuzzer's 1.64e6, on a plain mesh, a folded one (two nodes
// swapped) and one with a corner straight within Q16 rounding, stored in
// every kind: one decision from the three runtimes, and the expected one.
TEST(RuntimeAgreement, InvCellSweepOverMeshesAndKindsGetsOneDecision) {
  st::SyntheticModel folded = st::regular_model(st::RegularMesh{});
  std::swap(folded.node_x[6], folded.node_x[7]);
  const st::SyntheticModel meshes[3] = {st::regular_model(st::RegularMesh{}), folded,
                                        straight_corner_model(std::ldexp(1.0, -20))};
  const char* names[3] = {"plain", "folded", "straight corner"};
  const double nominal = meshes[0].inv_cell;
  // Exact in every kind (f32: 24 bits; fixed: a 30-bit raw value).
  const double refused[2] = {std::ldexp(1.0, -37), std::ldexp(1.0, 26)};
  const double accepted_ends[2] = {std::ldexp(1.0, -36), std::ldexp(1.0, 26) - 4.0};
  const double decades[5] = {1e5, 1e6, 1.640625e6, 3e6, 1e7};
  for (sc::ScalarKind kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    for (int k = 0; k < 3; ++k) {
      const sc::TableStatus mesh_status = k == 0 ? sc::TableStatus::kOutOfRange : sc::TableStatus::kBadMesh;
      auto check = [&](double v, sc::TableStatus want) {
        const Bytes b = with_inv_cell(meshes[k], kind, v);
        ASSERT_FALSE(b.empty()) << names[k] << " " << v;
        const Decisions d = load_three(b);
        EXPECT_EQ(d.d, want) << names[k] << ", kind " << int(kind) << ", inv_cell " << v;
        EXPECT_EQ(d.f, want) << names[k] << ", kind " << int(kind) << ", inv_cell " << v;
        EXPECT_EQ(d.q, want) << names[k] << ", kind " << int(kind) << ", inv_cell " << v;
      };
      check(nominal, k == 0 ? sc::TableStatus::kOk : sc::TableStatus::kBadMesh);
      for (double v : refused) check(v, sc::TableStatus::kOutOfRange);  // at conversion, before the mesh
      for (double v : accepted_ends) check(v, mesh_status);            // the mesh, or the plausibility's scale
      for (double v : decades) check(v, mesh_status);
    }
  }
}

// A node or the principal point 2^-18 px beyond
// the end of its range (exact in f64; float and Q16 round it onto the end):
// refused by double, loaded by float and fixed point before (found with the
// sweep that reproduced the case above). Now decided on the stored value in
// Q16: loaded by all three. f 2^-18 px below its limit is refused by all
// (compared exactly on the stored value).
TEST(RuntimeAgreement, ValuesWithinRoundingOfTheirRangeEndsGetOneDecision) {
  const double tiny = std::ldexp(1.0, -18);
  const st::SyntheticModel base = st::regular_model(st::RegularMesh{});
  const double W = base.width;
  struct Case {
    const char* what;
    double st::SyntheticModel::*field;  // or nullptr: node 0's x
    double value;
    sc::TableStatus want;
  };
  const Case cases[] = {
      {"node x below -W/2", nullptr, -0.5 * W - tiny, sc::TableStatus::kOk},
      {"x0 below -W/4", &st::SyntheticModel::x0, -0.25 * W - tiny, sc::TableStatus::kOk},
      {"y0 above 1.25 H", &st::SyntheticModel::y0, 1.25 * W + tiny, sc::TableStatus::kOk},
      {"f below 1.5 W", &st::SyntheticModel::f, 1.5 * W - tiny, sc::TableStatus::kOutOfRange},
  };
  for (const Case& c : cases) {
    st::SyntheticModel m = base;
    if (c.field == nullptr) {
      m.node_x[0] = c.value;
    } else {
      m.*c.field = c.value;
    }
    const Bytes b = st::pack_beyond_limits(m, sc::ScalarKind::kF64);
    ASSERT_FALSE(b.empty()) << c.what;
    EXPECT_ONE_DECISION(b, c.what);
    EXPECT_EQ(load_three(b).d, c.want) << c.what;
  }
}

// The index guess at a cell centre within rounding of kMaxLookupSteps - 1
// cells off (a regular 250-px lattice, the guess's offset pushed to
// 2.5 - 12/250 - 2^-e cells: cell 0's centre guessed 3 - 2^-e cells on):
// each runtime evaluated the guess in its own scalar, so double loaded
// tables that float and fixed point refused (lookup_unbounded), 148 of these
// 258 before. Now the guess is evaluated as the fixed-point runtime does, on
// the stored numbers, for every runtime.
TEST(RuntimeAgreement, IndexGuessWithinRoundingOfItsBoundGetsOneDecision) {
  st::SyntheticModel m = st::regular_model(st::RegularMesh{});
  for (std::size_t j = 0; j < m.ny; ++j) {
    for (std::size_t i = 0; i < m.nx; ++i) {
      m.node_x[j * m.nx + i] = 12.0 + 250.0 * static_cast<double>(i);
      m.node_y[j * m.nx + i] = 12.0 + 250.0 * static_cast<double>(j);
    }
  }
  const double guess[6] = {1.0 / 250.0, 0.0, 0.0, 0.0, 1.0 / 250.0, -12.0 / 250.0};
  for (int k = 0; k < 6; ++k) m.guess[k] = guess[k];
  m.inv_cell = 1.0 / 250.0;
  int refused = 0, loaded = 0;
  for (sc::ScalarKind kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    for (int e = 8; e <= 50; ++e) {
      for (double sign : {-1.0, 1.0}) {
        st::SyntheticModel c = m;
        c.guess[2] = 2.5 - 12.0 / 250.0 + sign * std::ldexp(1.0, -e);
        const Bytes b = st::pack_beyond_limits(c, kind);
        ASSERT_FALSE(b.empty());
        EXPECT_ONE_DECISION(b, c.guess[2]);
        const sc::TableStatus d = load_three(b).d;
        refused += d == sc::TableStatus::kLookupUnbounded ? 1 : 0;
        loaded += d == sc::TableStatus::kOk ? 1 : 0;
      }
    }
  }
  EXPECT_GT(refused, 0);  // the sweep crosses the bound
  EXPECT_GT(loaded, 0);
}

// The convexity test's product comparison at its limits (Q16 node
// differences of a 32768-px detector reach 2^32): exact where a signed
// 64-bit side would overflow.
TEST(RuntimeAgreement, StoredConvexityComparesProductsExactlyAtTheLimits) {
  using sf::detail::stored_geometry::product_greater;
  const std::int64_t big = (std::int64_t{1} << 32) - 1;
  EXPECT_TRUE(product_greater(big, big, big, big - 1));
  EXPECT_FALSE(product_greater(big, big - 1, big, big));
  EXPECT_FALSE(product_greater(big, big, big, big));
  EXPECT_FALSE(product_greater(-big, big, -big, big - 1));  // -big² < -big·(big - 1)
  EXPECT_TRUE(product_greater(-big, big - 1, -big, big));
  EXPECT_TRUE(product_greater(-big, -big, big, -big));      // big² > -big²
  EXPECT_FALSE(product_greater(0, big, 0, -big));
  EXPECT_TRUE(product_greater(0, big, 1, -1));
  EXPECT_FALSE(product_greater(1, -1, 0, 5));
}
