// The three runtimes (double, float, FixedPx) on tables at the edges of the
// load limits: one load decision from all three (decided in integers on the
// stored numbers), the same temperature-outside bit at the exact ends of the
// usable range. Cases found by the differential fuzz target
// (tests/fuzz/fuzz_table_diff.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_scurve_block.hpp"
#include "starcal/flight/fixed_convert.hpp"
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
