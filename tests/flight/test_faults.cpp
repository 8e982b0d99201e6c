// Flight faults: what the runtime does with centroids it cannot
// trust, with RAM upsets of its active table, and with bad tables offered
// while a good one is active. Tables come from synthetic_table.hpp (common/
// encoder only: these tests also run under qemu-user on PowerPC/AArch64).
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "starcal/common/status.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"

namespace {

using namespace starcal;
using common::ScalarKind;
using common::TableStatus;

constexpr std::size_t kCap = 12;  // runtime capacity: 12 x 12 nodes

template <typename S>
using Store = flight::TableStore<S, kCap, kCap>;

const ScalarKind kKinds[] = {ScalarKind::kF64, ScalarKind::kF32, ScalarKind::kFixed};

std::vector<std::uint8_t> table(ScalarKind kind, std::uint16_t nx = 6, std::uint16_t ny = 5) {
  starcal::testing::RegularMesh s;
  s.nx = nx;
  s.ny = ny;
  s.flagged_cell = 3;
  return starcal::testing::pack(starcal::testing::regular_model(s), kind);
}

// Uniform access to the three runtimes in double.
template <typename S>
struct Rt;
template <>
struct Rt<double> {
  static double in(double v) { return v; }
  static double px(double v) { return v; }
  static double vec(double v) { return v; }
};
template <>
struct Rt<float> {
  static float in(double v) { return static_cast<float>(v); }
  static double px(float v) { return static_cast<double>(v); }
  static double vec(float v) { return static_cast<double>(v); }
};
template <>
struct Rt<flight::FixedPx> {
  static flight::FixedPx in(double v) { return flight::fixed_from_double<16>(v); }
  static double px(flight::FixedPx v) { return flight::to_double(v); }
  static double vec(flight::FixedUnit v) { return flight::to_double(v); }
};

struct Answer {
  double x = 0, y = 0, vx = 0, vy = 0, vz = 0;
  common::StarStatus status = 0;
  bool operator==(const Answer& o) const {
    return std::memcmp(this, &o, sizeof(double) * 5) == 0 && status == o.status;
  }
};

template <typename S, typename Table>
Answer correct(const Table& t, double x, double y) {
  const auto r = flight::correct_star(t, Rt<S>::in(x), Rt<S>::in(y));
  return {Rt<S>::px(r.x_px), Rt<S>::px(r.y_px), Rt<S>::vec(r.v.x), Rt<S>::vec(r.v.y), Rt<S>::vec(r.v.z), r.status};
}

/// Probe centroids: inside the mesh, on the rim, off the detector.
std::vector<std::pair<double, double>> probes() {
  std::vector<std::pair<double, double>> p;
  for (int k = 0; k < 40; ++k) {
    p.emplace_back(3.0 + 25.3 * k, 1020.0 - 24.9 * k);
    p.emplace_back(511.5 + 11.0 * std::sin(k), 7.5 * k);
  }
  p.emplace_back(-0.5, -0.5);
  p.emplace_back(1023.4, 1023.4);
  p.emplace_back(1500.0, 200.0);
  return p;
}

template <typename S, typename Table>
std::vector<Answer> answers(const Table& t) {
  std::vector<Answer> a;
  for (const auto& [x, y] : probes()) a.push_back(correct<S>(t, x, y));
  return a;
}

template <typename S>
class FlightFaults : public ::testing::Test {};
using Scalars = ::testing::Types<double, float, flight::FixedPx>;
TYPED_TEST_SUITE(FlightFaults, Scalars);

// ---------------------------------------------------------------------------
// Centroids the corrector cannot trust.

// A fixed-point centroid has no NaN or infinity: this one runs in the two
// floating runtimes only.
template <typename S>
class FlightFloatingFaults : public ::testing::Test {};
using FloatingScalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(FlightFloatingFaults, FloatingScalars);

TYPED_TEST(FlightFloatingFaults, NonFiniteCentroidsAreFlaggedWithTheZeroVector) {
  using S = TypeParam;
  auto store = std::make_unique<Store<S>>();
  ASSERT_EQ(store->load_and_activate(table(ScalarKind::kF64).data(), table(ScalarKind::kF64).size()),
            TableStatus::kOk);
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const S cases[][2] = {{nan, S(500)}, {S(500), nan}, {inf, S(500)}, {S(500), -inf}, {nan, nan}, {-inf, inf}};
  for (const auto& c : cases) {
    const auto r = flight::correct_star(*store->active_unguarded(), c[0], c[1]);
    EXPECT_NE(r.status & common::kStarNonFinite, 0u) << c[0] << "," << c[1];
    EXPECT_EQ(r.v.x, S(0));
    EXPECT_EQ(r.v.y, S(0));
    EXPECT_EQ(r.v.z, S(0));
  }
}

TYPED_TEST(FlightFaults, OffDetectorCentroidsAreFlaggedWithADefinedUnitVector) {
  using S = TypeParam;
  for (ScalarKind kind : kKinds) {
    auto store = std::make_unique<Store<S>>();
    const auto bytes = table(kind);
    ASSERT_EQ(store->load_and_activate(bytes.data(), bytes.size()), TableStatus::kOk);
    const auto& t = *store->active_unguarded();
    // Just off each edge, far off, and absurdly far (finite) off.
    const double cases[][2] = {{-0.5001, 300.0}, {1023.5, 300.0}, {300.0, -0.51},  {300.0, 1023.5},
                               {-40.0, -40.0},   {1100.0, 1100.0}, {5000.0, 10.0}, {-2e4, 3e4},
                               {1e6, 500.0},     {500.0, -1e9},   {3e30, 3e30},   {-1e300, 10.0},
                               {1e308, -1e308}};
    for (const auto& c : cases) {
      const double x = c[0], y = c[1];
      if (std::is_same<S, float>::value && (std::fabs(x) > 3e38 || std::fabs(y) > 3e38)) continue;  // inf in float
      const Answer a = correct<S>(t, x, y);
      EXPECT_NE(a.status & common::kStarOffDetector, 0u) << "x=" << x << " y=" << y;
      EXPECT_EQ(a.status & common::kStarNonFinite, 0u) << "x=" << x << " y=" << y;
      const bool finite = std::isfinite(a.vx) && std::isfinite(a.vy) && std::isfinite(a.vz) &&
                          std::isfinite(a.x) && std::isfinite(a.y);
      EXPECT_TRUE(finite) << "stored kind " << int(kind) << ": off-detector centroid (" << x << ", " << y
                          << ") gives corrected (" << a.x << ", " << a.y << ") and vector (" << a.vx << ", "
                          << a.vy << ", " << a.vz << ")";
      const double n = std::sqrt(a.vx * a.vx + a.vy * a.vy + a.vz * a.vz);
      EXPECT_NEAR(n, 1.0, 1e-5) << "x=" << x << " y=" << y;
      EXPECT_GT(a.vz, 0.0) << "x=" << x << " y=" << y;
    }
  }
}

TYPED_TEST(FlightFaults, OnDetectorCentroidsKeepOkOrRimFlagsOnly) {
  using S = TypeParam;
  auto store = std::make_unique<Store<S>>();
  const auto bytes = table(ScalarKind::kF64);
  ASSERT_EQ(store->load_and_activate(bytes.data(), bytes.size()), TableStatus::kOk);
  for (const auto& [x, y] : probes()) {
    if (x >= 1023.5) continue;
    const Answer a = correct<S>(*store->active_unguarded(), x, y);
    EXPECT_EQ(a.status & (common::kStarOffDetector | common::kStarNonFinite), 0u) << x << "," << y;
    EXPECT_NEAR(std::sqrt(a.vx * a.vx + a.vy * a.vy + a.vz * a.vz), 1.0, 1e-5);
  }
}

// ---------------------------------------------------------------------------
// RAM upsets of the active table, caught by verify().

TYPED_TEST(FlightFaults, VerifyCatchesABitFlipInEachDecodedField) {
  using S = TypeParam;
  for (ScalarKind kind : kKinds) {
    auto store = std::make_unique<Store<S>>();
    const auto bytes = table(kind);
    ASSERT_EQ(store->load_and_activate(bytes.data(), bytes.size()), TableStatus::kOk);
    ASSERT_EQ(store->verify(), TableStatus::kOk);
    auto* t = flight::TableStoreFaultInjection::active_table(*store);
    ASSERT_NE(t, nullptr);
    // One field of each kind; flip, verify, restore, verify again.
    std::vector<std::pair<const char*, std::pair<void*, std::size_t>>> fields = {
        {"node_x[7]", {&t->node_x[7], sizeof t->node_x[7]}},
        {"node_y[0]", {&t->node_y[0], sizeof t->node_y[0]}},
        {"cell[4].gx[1]", {&t->cell(4)[flight::CellWord::gx(1)], sizeof t->cell_words[0]}},
        {"cell[19].gy[3]", {&t->cell(19)[flight::CellWord::gy(3)], sizeof t->cell_words[0]}},
        {"rx[5]", {&t->rx[5], sizeof t->rx[5]}},
        {"ry[0]", {&t->ry[0], sizeof t->ry[0]}},
        {"f", {&t->f, sizeof t->f}},
        {"x0", {&t->x0, sizeof t->x0}},
        {"inv_f", {&t->inv_f, sizeof t->inv_f}},
        {"inv_cell", {&t->inv_cell, sizeof t->inv_cell}},
        {"ux", {&t->ux, sizeof t->ux}},
        {"cell_flags[2]", {&t->cell_flags[2], sizeof t->cell_flags[2]}},
        {"info.nx", {&t->info.nx, sizeof t->info.nx}},
        {"det_hi_x", {&t->det_hi_x, sizeof t->det_hi_x}},
    };
    for (const auto& [name, where] : fields) {
      auto* p = static_cast<unsigned char*>(where.first);
      for (std::size_t bit = 0; bit < 8 * where.second; bit += 5) {
        p[bit / 8] = static_cast<unsigned char>(p[bit / 8] ^ (1u << (bit % 8)));
        EXPECT_EQ(store->verify(), TableStatus::kBadCrc) << name << " bit " << bit << " kind " << int(kind);
        p[bit / 8] = static_cast<unsigned char>(p[bit / 8] ^ (1u << (bit % 8)));
        EXPECT_EQ(store->verify(), TableStatus::kOk) << name << " bit " << bit;
      }
    }
  }
}

// Every byte of the decoded table object, one bit each: either verify()
// reports the upset, or the upset does not change a single answer.
TYPED_TEST(FlightFaults, EveryUndetectedUpsetLeavesEveryAnswerUnchanged) {
  using S = TypeParam;
  // A tight capacity (6 x 6) keeps the object small: one run per byte.
  auto store = std::make_unique<flight::TableStore<S, 6, 6>>();
  const auto bytes = table(ScalarKind::kF64, 5, 4);
  ASSERT_EQ(store->load_and_activate(bytes.data(), bytes.size()), TableStatus::kOk);
  const auto reference = answers<S>(*store->active_unguarded());
  auto* t = flight::TableStoreFaultInjection::active_table(*store);
  auto* raw = reinterpret_cast<unsigned char*>(t);
  std::size_t caught = 0, harmless = 0;
  for (std::size_t k = 0; k < sizeof *t; ++k) {
    const unsigned char mask = static_cast<unsigned char>(1u << (k % 8));
    raw[k] = static_cast<unsigned char>(raw[k] ^ mask);
    if (store->verify() == TableStatus::kBadCrc) {
      ++caught;
    } else {
      ++harmless;
      const auto now = answers<S>(*store->active_unguarded());
      for (std::size_t m = 0; m < now.size(); ++m) {
        ASSERT_TRUE(now[m] == reference[m]) << "an upset of byte " << k << " of the decoded table changes answer "
                                            << m << " and verify() does not see it";
      }
    }
    raw[k] = static_cast<unsigned char>(raw[k] ^ mask);
  }
  EXPECT_EQ(store->verify(), TableStatus::kOk);
  EXPECT_GT(caught, 0u);
  this->RecordProperty("upsets_caught", static_cast<int>(caught));
  this->RecordProperty("upsets_harmless", static_cast<int>(harmless));
}

// ---------------------------------------------------------------------------
// Bad tables offered while a good one is active.

std::vector<std::vector<std::uint8_t>> bad_tables(ScalarKind kind) {
  std::vector<std::vector<std::uint8_t>> bad;
  const auto good = table(kind, 7, 6);
  for (std::size_t len : {std::size_t{0}, std::size_t{1}, std::size_t{31}, std::size_t{36}, good.size() / 2,
                          good.size() - 4, good.size() - 1}) {
    bad.emplace_back(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(len));
  }
  for (std::size_t k = 0; k < good.size(); k += 13) {  // altered byte, CRC left stale
    auto t = good;
    t[k] = static_cast<std::uint8_t>(t[k] ^ 0x5Au);
    bad.push_back(t);
  }
  {  // larger mesh than the runtime's capacity, correctly sealed
    bad.push_back(table(kind, static_cast<std::uint16_t>(kCap + 1), 4));
  }
  {  // resealed with a NaN / absurd node / folded cell
    const std::size_t w = common::scalar_width(static_cast<std::uint8_t>(kind));
    const auto g = common::table_geometry(w, 7, 6);
    auto t = good;
    if (kind == ScalarKind::kF64) common::put_f64(t.data() + common::scalar_offset(g, g.node_x_index + 3), NAN);
    if (kind == ScalarKind::kF32) common::put_f32(t.data() + common::scalar_offset(g, g.node_x_index + 3), NAN);
    if (kind == ScalarKind::kFixed) common::put_i32(t.data() + common::scalar_offset(g, g.node_x_index + 3), 0x7FFFFFFF);
    starcal::testing::reseal(t);
    bad.push_back(t);
    auto u = good;  // swap two nodes: folded cells
    std::vector<std::uint8_t> tmp(w);
    std::memcpy(tmp.data(), u.data() + common::scalar_offset(g, g.node_x_index + 8), w);
    std::memcpy(u.data() + common::scalar_offset(g, g.node_x_index + 8),
                u.data() + common::scalar_offset(g, g.node_x_index + 9), w);
    std::memcpy(u.data() + common::scalar_offset(g, g.node_x_index + 9), tmp.data(), w);
    starcal::testing::reseal(u);
    bad.push_back(u);
  }
  return bad;
}

TYPED_TEST(FlightFaults, RefusedLoadsLeaveTheActiveTableAsItWas) {
  using S = TypeParam;
  for (ScalarKind kind : kKinds) {
    auto store = std::make_unique<Store<S>>();
    const auto good = table(kind);
    ASSERT_EQ(store->load_and_activate(good.data(), good.size()), TableStatus::kOk);
    const auto* before = store->active_unguarded();
    const auto reference = answers<S>(*before);
    int n = 0;
    for (const auto& b : bad_tables(kind)) {
      const TableStatus st = store->load(b.data(), b.size());
      EXPECT_NE(st, TableStatus::kOk) << "bad table " << n << " accepted";
      EXPECT_EQ(store->activate(), TableStatus::kNothingToActivate) << "bad table " << n;
      ASSERT_EQ(store->active_unguarded(), before);
      ASSERT_EQ(store->verify(), TableStatus::kOk);
      ++n;
    }
    EXPECT_TRUE(answers<S>(*store->active_unguarded()) == reference);
  }
}

TYPED_TEST(FlightFaults, CapacityIsCheckedBeforeAnythingElse) {
  using S = TypeParam;
  auto store = std::make_unique<Store<S>>();
  const auto big = table(ScalarKind::kF64, static_cast<std::uint16_t>(kCap + 1), static_cast<std::uint16_t>(kCap));
  EXPECT_EQ(store->load(big.data(), big.size()), TableStatus::kExceedsCapacity);
  const auto wide = table(ScalarKind::kF32, 3, static_cast<std::uint16_t>(kCap + 5));
  EXPECT_EQ(store->load(wide.data(), wide.size()), TableStatus::kExceedsCapacity);
  EXPECT_FALSE(store->has_active());
  EXPECT_EQ(store->verify(), TableStatus::kNoActiveTable);
  EXPECT_EQ(store->activate(), TableStatus::kNothingToActivate);
}

// A table whose coefficients are finite but absurd must not be accepted by
// one runtime and give the zero vector with status ok: every runtime refuses
// what the fixed-point runtime's documented ranges exclude.
TYPED_TEST(FlightFaults, AbsurdButFiniteCoefficientsAreRefusedByEveryRuntime) {
  using S = TypeParam;
  const auto g = common::table_geometry(8, 6, 5);
  struct Case {
    const char* what;
    std::size_t index;
    double value;
  };
  const Case cases[] = {{"cell gx0 = 1e29 px", g.cell_index + 8 * 2, 1e29},
                        {"cell gy3 = -4e6 px", g.cell_index + 8 * 7 + 7, -4e6},
                        {"rx[0] = 1e30 px", common::sc::kRx, 1e30},
                        {"x0 = 1e25 px", common::sc::kX0, 1e25}};
  for (const Case& c : cases) {
    auto t = table(ScalarKind::kF64);
    common::put_f64(t.data() + common::scalar_offset(g, c.index), c.value);
    starcal::testing::reseal(t);
    auto store = std::make_unique<Store<S>>();
    const TableStatus st = store->load(t.data(), t.size());
    if (st == TableStatus::kOk) {
      ASSERT_EQ(store->activate(), TableStatus::kOk);
      const Answer a = correct<S>(*store->active_unguarded(), 500.0, 500.0);
      ADD_FAILURE() << c.what << ": accepted; centroid (500, 500) -> (" << a.x << ", " << a.y << "), vector ("
                    << a.vx << ", " << a.vy << ", " << a.vz << "), status " << int(a.status);
    } else {
      EXPECT_EQ(st, TableStatus::kOutOfRange) << c.what;
    }
  }
}

}  // namespace
