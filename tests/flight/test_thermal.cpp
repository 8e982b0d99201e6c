// The temperature block and the per-frame optics: the writer (the block
// after the body, optional), the decoder's refusals (sizes, bytes, values,
// the optics over the whole usable range: at its margins and at a
// quadratic's vertex), the frame against the reference evaluation
// (common::thermal_parameter), the clamp and its status bit, a non-finite
// temperature refused, tables without the block answering exactly as
// before, batch and frame bit-identical to one star at a time, float and
// fixed point against double at several temperatures, and the scrub.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_thermal_block.hpp"
#include "starcal/common/thermal_model.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"
#include "support/runtime_scalars.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr auto kKinds = {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed};

template <typename S>
sf::CoefficientTable<S, 16, 16>& slot(int k = 0) {
  static sf::CoefficientTable<S, 16, 16> t[2];
  return t[k];
}

template <typename S>
sc::TableStatus load(const Bytes& b, int k = 0) {
  return sf::decode_table(b.data(), b.size(), slot<S>(k));
}

sc::TableStatus load_all(const Bytes& b) {
  const sc::TableStatus d = load<double>(b), f = load<float>(b), q = load<sf::FixedPx>(b);
  EXPECT_EQ(d, f) << "double and float runtimes disagree";
  EXPECT_EQ(d, q) << "double and fixed runtimes disagree";
  return d;
}

template <typename S>
S scalar(double v) {
  return starcal::testing::to_scalar<S>(v);
}

template <typename V>
double real(V v) {
  if constexpr (std::is_floating_point<V>::value) {
    return static_cast<double>(v);
  } else {
    return sf::to_double(v);
  }
}

/// The thermal table of m in kind with its thermal payload patched by f.
template <typename F>
Bytes patched(const st::SyntheticModel& m, sc::ScalarKind kind, F f) {
  Bytes b = st::pack(m, kind);
  const auto g = sc::table_geometry(b[sc::hdr::kWidth], sc::get_u16(b.data() + sc::hdr::kNx),
                                    sc::get_u16(b.data() + sc::hdr::kNy));
  sc::BlockList list;
  EXPECT_EQ(sc::parse_table_blocks(b.data(), g.body_end, b.size() - 4u, list), sc::TableStatus::kOk);
  const sc::BlockRef* r = list.find(sc::BlockTag::kThermal);
  EXPECT_NE(r, nullptr);
  if (r == nullptr) return b;
  std::uint8_t* p = b.data() + r->payload_offset;
  f(p, r->length);
  st::reseal(b);
  return b;
}

/// The model with its temperature model changed by f.
template <typename F>
st::SyntheticModel thermal_with(F f) {
  st::SyntheticModel m = st::default_thermal_model();
  f(m.thermal);
  return m;
}

template <typename S>
bool same_star(const sf::CorrectedStar<S, typename sf::TableRepr<S>::Vec>& a,
               const sf::CorrectedStar<S, typename sf::TableRepr<S>::Vec>& b) {
  return std::memcmp(&a.x_px, &b.x_px, sizeof a.x_px) == 0 && std::memcmp(&a.y_px, &b.y_px, sizeof a.y_px) == 0 &&
         std::memcmp(&a.v, &b.v, sizeof a.v) == 0 && a.status == b.status;
}

}  // namespace

TEST(ThermalBlock, WriterAppendsOneOptionalBlockAfterTheBody) {
  const auto m = st::default_thermal_model();
  auto plain = m;
  plain.has_thermal = false;
  for (auto kind : kKinds) {
    const Bytes b = st::pack(m, kind), p = st::pack(plain, kind);
    ASSERT_FALSE(b.empty());
    EXPECT_EQ(sc::get_u16(b.data() + sc::hdr::kVersion), sc::kFormatVersionBlocks);
    EXPECT_EQ(sc::get_u16(p.data() + sc::hdr::kVersion), sc::kFormatVersionPlain);
    const std::size_t w = sc::scalar_width(b[sc::hdr::kKind]);
    EXPECT_EQ(b.size(), p.size() + 8u + sc::thermal_payload_size(w));
    sc::BlockList list;
    ASSERT_EQ(sc::parse_table_blocks(b.data(), p.size() - 4u, b.size() - 4u, list), sc::TableStatus::kOk);
    ASSERT_EQ(list.count, 1u);
    EXPECT_EQ(list.blocks[0].tag, static_cast<std::uint16_t>(sc::BlockTag::kThermal));
    EXPECT_EQ(list.blocks[0].flags, 0u);  // optional: a runtime that skips it corrects at reference_c
    EXPECT_EQ(list.blocks[0].length, 8u + 45u * w);
    ASSERT_EQ(load_all(b), sc::TableStatus::kOk);
    EXPECT_EQ(slot<double>().thermal.order, 2);
    EXPECT_EQ(slot<sf::FixedPx>().thermal.order, 2);
    EXPECT_EQ(slot<sf::FixedPx>().thermal.reference, 20 * 65536);
    EXPECT_EQ(slot<sf::FixedPx>().thermal.lo, -25 * 65536);
    EXPECT_EQ(slot<sf::FixedPx>().thermal.hi, 65 * 65536);
  }
  // With an S-curve too: both blocks, the thermal one last.
  auto both = m;
  both.has_scurve = true;
  both.scurve = st::default_scurve_model().scurve;
  const Bytes b = st::pack(both, sc::ScalarKind::kF64);
  ASSERT_EQ(load_all(b), sc::TableStatus::kOk);
  EXPECT_EQ(slot<double>().scurve.bins, 12);
  EXPECT_EQ(slot<double>().thermal.order, 2);
}

TEST(ThermalBlock, WriterRefusesAnOrderOtherThanOneOrTwo) {
  for (std::uint8_t order : {std::uint8_t{0}, std::uint8_t{3}}) {
    auto m = thermal_with([&](sc::ThermalModel& t) { t.order = order; });
    EXPECT_TRUE(st::pack(m, sc::ScalarKind::kF64).empty());
  }
  auto m = thermal_with([](sc::ThermalModel& t) { t.order = 1; });  // order 1 keeps d2: not linear
  EXPECT_TRUE(st::pack(m, sc::ScalarKind::kF64).empty());
}

TEST(ThermalBlock, StructuralRefusals) {
  const auto m = st::default_thermal_model();
  for (auto kind : kKinds) {
    EXPECT_EQ(load_all(patched(m, kind, [](std::uint8_t* p, std::size_t) { p[sc::thb::kOrder] = 3u; })),
              sc::TableStatus::kBadBlock);
    EXPECT_EQ(load_all(patched(m, kind, [](std::uint8_t* p, std::size_t) { p[sc::thb::kOrder] = 0u; })),
              sc::TableStatus::kBadBlock);
    EXPECT_EQ(load_all(patched(m, kind, [](std::uint8_t* p, std::size_t) { p[sc::thb::kReserved + 2] = 1u; })),
              sc::TableStatus::kReservedNonZero);
    const bool fixed = kind == sc::ScalarKind::kFixed;
    EXPECT_EQ(load_all(patched(m, kind, [&](std::uint8_t* p, std::size_t) { p[sc::thb::kQD1] = static_cast<std::uint8_t>(fixed ? 63u : 1u); })),
              sc::TableStatus::kReservedNonZero);
  }
  // Length: one scalar short (the block keeps its room: its last scalar
  // becomes padding).
  EXPECT_EQ(load_all(patched(m, sc::ScalarKind::kF64,
                             [](std::uint8_t* p, std::size_t n) {
                               sc::put_f64(p + n - 8u, 0.0);  // the bytes that become padding are zero
                               sc::put_u32(p - 4, static_cast<std::uint32_t>(n - 8u));
                             })),
            sc::TableStatus::kBadBlock);
  // Non-finite scalars (floating kinds).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(load_all(patched(m, sc::ScalarKind::kF64,
                             [&](std::uint8_t* p, std::size_t) { sc::put_f64(p + 8 + 8 * (sc::thb::kD1 + 4), nan); })),
            sc::TableStatus::kNonFinite);
  EXPECT_EQ(load_all(patched(m, sc::ScalarKind::kF32, [&](std::uint8_t* p, std::size_t) {
              sc::put_f32(p + 8 + 4 * sc::thb::kHi, std::numeric_limits<float>::infinity());
            })),
            sc::TableStatus::kNonFinite);
}

TEST(ThermalBlock, ValueRefusals) {
  using T = sc::ThermalModel;
  const std::vector<st::SyntheticModel> bad = {
      thermal_with([](T& t) { t.reference_c = -21.0; }),                 // below lo
      thermal_with([](T& t) { t.reference_c = 61.0; }),                  // above hi
      thermal_with([](T& t) { t.lo_c = -150.0; t.hi_c = 60.5; }),        // span above 200 °C
      thermal_with([](T& t) { t.hi_c = 1200.0; t.lo_c = 1100.0; t.reference_c = 1150.0; }),  // beyond 1000 °C
      thermal_with([](T& t) { t.d1[sc::thp::kRx + 2] = 65.0; }),         // |d1| > 64
      thermal_with([](T& t) { t.d2[sc::thp::kY0] = -0.07; }),           // |d2| > 1/16
      // f leaves [1.5·max(W, H), ...] only within the margin: 2900 - 30.5·45 < 1536.
      thermal_with([](T& t) { t.d1[sc::thp::kF] = -30.5; t.d2[sc::thp::kF] = 0.0; }),
      // the principal point leaves the box at the cold end of the range.
      thermal_with([](T& t) { t.d1[sc::thp::kX0] = 17.5; t.d2[sc::thp::kX0] = 0.0; }),
      // a coefficient above 256 px.
      thermal_with([](T& t) { t.d1[sc::thp::kRy] = 6.0; }),
  };
  for (const auto& m : bad) {
    for (auto kind : kKinds) {
      const Bytes b = st::pack(m, kind);
      ASSERT_FALSE(b.empty());
      EXPECT_EQ(load_all(b), sc::TableStatus::kOutOfRange) << "kind " << static_cast<int>(kind);
    }
  }
  // The same f slope within the calibrated range alone (no margin) would pass:
  // 2900 - 30.5·40 = 1680 >= 1536; and with the margin -25 °C end: fine too.
  // Order 1 with a non-zero d2 in the bytes: refused.
  const auto lin = st::default_thermal_model(1u, 1u);
  EXPECT_EQ(load_all(st::pack(lin, sc::ScalarKind::kF64)), sc::TableStatus::kOk);
  EXPECT_EQ(load_all(patched(lin, sc::ScalarKind::kF64,
                             [](std::uint8_t* p, std::size_t) { sc::put_f64(p + 8 + 8 * (sc::thb::kD2 + 5), 1e-6); })),
            sc::TableStatus::kOutOfRange);
}

TEST(ThermalBlock, QuadraticIsBoundedAtItsVertex) {
  // rx[0] and rx[1] bulge by 100 px at d = 40 °C (inside the range) and are
  // back near their base at both ends: a check of the ends alone would
  // accept the table; the total correction bound at the vertex refuses it.
  auto m = thermal_with([](sc::ThermalModel& t) {
    t.reference_c = -20.0;  // the range in d: [-5, 85] °C
    for (std::size_t k : {sc::thp::kRx, sc::thp::kRx + 1}) {
      t.d1[k] = 5.0;
      t.d2[k] = -0.0625;
    }
  });
  for (auto kind : kKinds) EXPECT_EQ(load_all(st::pack(m, kind)), sc::TableStatus::kOutOfRange);
  // A quarter of the bulge is fine.
  for (std::size_t k : {sc::thp::kRx, sc::thp::kRx + 1}) {
    m.thermal.d1[k] = 1.25;
    m.thermal.d2[k] = -0.015625;
  }
  for (auto kind : kKinds) EXPECT_EQ(load_all(st::pack(m, kind)), sc::TableStatus::kOk);
}

namespace {

/// The frame's optics against the reference evaluation, in the runtime S.
template <typename S>
void expect_reference_optics(const st::SyntheticModel& m, double t_c, double tol_px, double tol_coef) {
  const auto& t = slot<S>();
  sf::FrameOptics<S> o;
  ASSERT_EQ(sf::optics_at(t, scalar<S>(t_c), o), sc::TableStatus::kOk);
  bool outside = false;
  const double used = sc::thermal_used_temperature(m.thermal, t_c, outside);
  EXPECT_EQ(o.status, outside ? sc::kStarTemperatureOutsideCalibration : sc::kStarOk) << t_c;
  const double base[3] = {m.f, m.x0, m.y0};
  auto px = [](auto v) {
    if constexpr (std::is_same<S, sf::FixedPx>::value) {
      return static_cast<double>(v) / 65536.0;
    } else {
      return static_cast<double>(v);
    }
  };
  auto coef = [](auto v) {
    if constexpr (std::is_same<S, sf::FixedPx>::value) {
      return static_cast<double>(v) / 1048576.0;
    } else {
      return static_cast<double>(v);
    }
  };
  EXPECT_NEAR(px(o.f), sc::thermal_parameter(m.thermal, sc::thp::kF, base[0], used), tol_px) << t_c;
  EXPECT_NEAR(px(o.x0), sc::thermal_parameter(m.thermal, sc::thp::kX0, base[1], used), tol_px) << t_c;
  EXPECT_NEAR(px(o.y0), sc::thermal_parameter(m.thermal, sc::thp::kY0, base[2], used), tol_px) << t_c;
  for (std::size_t k = 0; k < 9u; ++k) {
    EXPECT_NEAR(coef(o.rx[k]), sc::thermal_parameter(m.thermal, sc::thp::kRx + k, m.rx[k], used), tol_coef);
    EXPECT_NEAR(coef(o.ry[k]), sc::thermal_parameter(m.thermal, sc::thp::kRy + k, m.ry[k], used), tol_coef);
  }
}

}  // namespace

TEST(FrameOptics, OpticsFollowTheReferenceEvaluationAndClampBeyondTheMargin) {
  const auto m = st::default_thermal_model();
  ASSERT_EQ(load<double>(st::pack(m, sc::ScalarKind::kF64)), sc::TableStatus::kOk);
  ASSERT_EQ(load<float>(st::pack(m, sc::ScalarKind::kF32)), sc::TableStatus::kOk);
  ASSERT_EQ(load<sf::FixedPx>(st::pack(m, sc::ScalarKind::kFixed)), sc::TableStatus::kOk);
  for (double t_c : {20.0, -20.0, 0.0, 37.25, 60.0, -25.0, 65.0, -25.01, 65.01, -120.0, 300.0}) {
    expect_reference_optics<double>(m, t_c, 1e-9, 1e-12);
    expect_reference_optics<float>(m, t_c, 5e-4, 2e-6);
    expect_reference_optics<sf::FixedPx>(m, t_c, 2e-5, 2e-6);
  }
}

TEST(FrameOptics, NonFiniteTemperatureIsRefusedAndLeavesTheFrame) {
  const auto m = st::default_thermal_model();
  ASSERT_EQ(load<double>(st::pack(m, sc::ScalarKind::kF64)), sc::TableStatus::kOk);
  ASSERT_EQ(load<float>(st::pack(m, sc::ScalarKind::kF32)), sc::TableStatus::kOk);
  sf::FrameOptics<double> o;
  ASSERT_EQ(sf::optics_at(slot<double>(), 100.0, o), sc::TableStatus::kOk);
  const sf::FrameOptics<double> before = o;
  for (double t : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(sf::optics_at(slot<double>(), t, o), sc::TableStatus::kNonFinite);
    EXPECT_EQ(std::memcmp(&o, &before, sizeof o), 0);
  }
  sf::FrameOptics<float> of;
  ASSERT_EQ(sf::optics_at(slot<float>(), 10.0f, of), sc::TableStatus::kOk);
  const sf::FrameOptics<float> bf = of;
  EXPECT_EQ(sf::optics_at(slot<float>(), std::numeric_limits<float>::quiet_NaN(), of), sc::TableStatus::kNonFinite);
  EXPECT_EQ(std::memcmp(&of, &bf, sizeof of), 0);
  // The stars keep the previous (clamped, flagged) temperature.
  EXPECT_EQ(sf::correct_star(slot<double>(), o, 300.0, 400.0).status & sc::kStarTemperatureOutsideCalibration,
            sc::kStarTemperatureOutsideCalibration);
}

namespace {

template <typename S>
void expect_frame_is_table(const Bytes& b) {
  ASSERT_EQ(load<S>(b), sc::TableStatus::kOk);
  const auto& t = slot<S>();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-40.0, 1100.0);
  for (double t_c : {-300.0, 0.0, 20.0, 1e6}) {
    sf::FrameOptics<S> o;
    ASSERT_EQ(sf::optics_at(t, scalar<S>(t_c), o), sc::TableStatus::kOk);
    EXPECT_EQ(o.status, sc::kStarOk);
    for (int k = 0; k < 2000; ++k) {
      const S x = scalar<S>(u(rng)), y = scalar<S>(u(rng));
      ASSERT_TRUE(same_star<S>(sf::correct_star(t, o, x, y), sf::correct_star(t, x, y))) << t_c;
    }
  }
}

}  // namespace

TEST(FrameOptics, WithoutTheBlockTheFrameIsTheTableAtAnyTemperature) {
  for (const auto& m : {st::default_model(), st::default_scurve_model()}) {  // version 1, version 2 with an S-curve
    expect_frame_is_table<double>(st::pack(m, sc::ScalarKind::kF64));
    expect_frame_is_table<float>(st::pack(m, sc::ScalarKind::kF32));
    expect_frame_is_table<sf::FixedPx>(st::pack(m, sc::ScalarKind::kFixed));
  }
}

TEST(FrameOptics, AtTheReferenceTemperatureTheFrameIsTheTable) {
  const auto m = st::default_thermal_model();
  auto check = [&](auto tag, sc::ScalarKind kind) {
    using S = decltype(tag);
    ASSERT_EQ(load<S>(st::pack(m, kind)), sc::TableStatus::kOk);
    sf::FrameOptics<S> o;
    ASSERT_EQ(sf::optics_at(slot<S>(), scalar<S>(20.0), o), sc::TableStatus::kOk);
    for (int k = 0; k < 500; ++k) {
      const S x = scalar<S>(1.9 * k + 0.3), y = scalar<S>(1020.0 - 2.03 * k);
      // Without optics: the same vector, flagged as the reference temperature's.
      auto plain = sf::correct_star(slot<S>(), x, y);
      const auto framed = sf::correct_star(slot<S>(), o, x, y);
      ASSERT_EQ(plain.status, framed.status | sc::kStarReferenceTemperature) << k;
      ASSERT_EQ(framed.status & sc::kStarReferenceTemperature, 0) << k;
      plain.status = framed.status;
      ASSERT_TRUE(same_star<S>(framed, plain));
    }
    // The batch and the frame batch without optics carry the bit as correct_star does.
    constexpr std::size_t kN = 40;
    S xs[kN], ys[kN];
    for (std::size_t k = 0; k < kN; ++k) {
      xs[k] = scalar<S>(25.0 * static_cast<double>(k) + 3.3);
      ys[k] = scalar<S>(1000.0 - 24.0 * static_cast<double>(k));
    }
    sf::CorrectedStar<S, typename sf::TableRepr<S>::Vec> batch[kN];
    static sf::StarFrame<S, kN> frame;
    ASSERT_EQ(sf::correct_batch(slot<S>(), xs, ys, kN, batch), kN);
    ASSERT_EQ(sf::correct_frame(slot<S>(), xs, ys, kN, frame), kN);
    for (std::size_t k = 0; k < kN; ++k) {
      const auto one = sf::correct_star(slot<S>(), xs[k], ys[k]);
      EXPECT_NE(one.status & sc::kStarReferenceTemperature, 0) << k;
      EXPECT_TRUE(same_star<S>(batch[k], one)) << k;
      EXPECT_EQ(frame.status[k], one.status) << k;
      EXPECT_EQ(std::memcmp(&frame.vx[k], &one.v.x, sizeof one.v.x), 0) << k;
    }
  };
  check(double{}, sc::ScalarKind::kF64);
  check(float{}, sc::ScalarKind::kF32);
  check(sf::FixedPx{}, sc::ScalarKind::kFixed);
}

TEST(FrameOptics, FrameOfAnotherTableGivesTheZeroVectorAndNoTable) {
  ASSERT_EQ(load<double>(st::pack(st::default_thermal_model(), sc::ScalarKind::kF64), 0), sc::TableStatus::kOk);
  ASSERT_EQ(load<double>(st::pack(st::default_thermal_model(2u), sc::ScalarKind::kF64), 1), sc::TableStatus::kOk);
  sf::FrameOptics<double> o;
  ASSERT_EQ(sf::optics_at(slot<double>(0), 30.0, o), sc::TableStatus::kOk);
  const auto r = sf::correct_star(slot<double>(1), o, 300.0, 400.0);
  EXPECT_EQ(r.status, sc::kStarNoTable);
  EXPECT_EQ(r.v.x, 0.0);
  EXPECT_EQ(r.v.z, 0.0);
  const sf::FrameOptics<double> never;  // never made
  EXPECT_EQ(sf::correct_star(slot<double>(0), never, 300.0, 400.0).status, sc::kStarNoTable);
  static sf::StarFrame<double, 8> out;
  const double xs[2] = {1.0, 2.0}, ys[2] = {3.0, 4.0};
  ASSERT_EQ(sf::correct_frame(slot<double>(1), o, xs, ys, 2, out), 2u);
  EXPECT_EQ(out.status[0], sc::kStarNoTable);
  EXPECT_EQ(out.vz[1], 0.0);
}

namespace {

/// t with an unknown optional block (4 payload bytes) before its CRC:
/// version 2, resealed. Returns the payload's offset.
std::size_t add_free_block(Bytes& t) {
  Bytes b(12u, 0u);
  sc::put_u16(b.data(), 0x7F01u);  // unknown, not must-understand: skipped
  sc::put_u32(b.data() + 4, 4u);
  t.insert(t.end() - 4, b.begin(), b.end());
  sc::put_u16(t.data() + sc::hdr::kVersion, sc::kFormatVersionBlocks);
  sc::put_u32(t.data() + sc::hdr::kTotalSize, static_cast<std::uint32_t>(t.size()));
  st::reseal(t);
  return t.size() - 8u;
}

/// Sets the 4 bytes at `at` so that t's CRC becomes `target` (CRC-32 is
/// affine over GF(2): solve for the bits to flip), and reseals.
bool forge_crc(Bytes& t, std::size_t at, std::uint32_t target) {
  const std::size_t n = t.size() - 4u;
  const std::uint32_t base = sc::crc32(t.data(), n);
  std::uint32_t col[32];
  for (int i = 0; i < 32; ++i) {
    t[at + static_cast<std::size_t>(i / 8)] ^= static_cast<std::uint8_t>(1u << (i % 8));
    col[i] = sc::crc32(t.data(), n) ^ base;
    t[at + static_cast<std::size_t>(i / 8)] ^= static_cast<std::uint8_t>(1u << (i % 8));
  }
  // Gaussian elimination: rows = the 32 columns with their bit masks.
  std::uint32_t vec[32], mask[32];
  for (int i = 0; i < 32; ++i) {
    vec[i] = col[i];
    mask[i] = 1u << i;
  }
  std::uint32_t want = base ^ target, flips = 0u;
  for (int bit = 31, row = 0; bit >= 0; --bit) {
    int p = -1;
    for (int r = row; r < 32 && p < 0; ++r) p = (vec[r] >> bit) & 1u ? r : -1;
    if (p < 0) continue;
    std::swap(vec[p], vec[row]);
    std::swap(mask[p], mask[row]);
    for (int r = 0; r < 32; ++r) {
      if (r != row && ((vec[r] >> bit) & 1u)) {
        vec[r] ^= vec[row];
        mask[r] ^= mask[row];
      }
    }
    if ((want >> bit) & 1u) {
      want ^= vec[row];
      flips ^= mask[row];
    }
    ++row;
  }
  if (want != 0u) return false;
  for (int i = 0; i < 32; ++i) {
    if ((flips >> i) & 1u) t[at + static_cast<std::size_t>(i / 8)] ^= static_cast<std::uint8_t>(1u << (i % 8));
  }
  st::reseal(t);
  return sc::get_u32(t.data() + n) == target;
}

template <typename S>
void expect_frame_tied_to_its_load(sc::ScalarKind kind) {
  static sf::TableStore<S, 16, 16> store;
  Bytes a = st::pack(st::default_thermal_model(), kind);
  st::SyntheticModel mb = st::default_thermal_model();
  mb.f *= 1.01;  // another lens: ~700" apart near the detector's edge
  mb.thermal = st::paper_thermal(mb);
  Bytes b = st::pack(mb, kind);
  add_free_block(a);
  const std::size_t at = add_free_block(b);
  ASSERT_TRUE(forge_crc(b, at, sc::get_u32(a.data() + a.size() - 4u)));
  ASSERT_EQ(store.load_and_activate(a.data(), a.size()), sc::TableStatus::kOk);
  sf::FrameOptics<S> o;
  ASSERT_EQ(sf::optics_at(*store.active_unguarded(), scalar<S>(30.0), o), sc::TableStatus::kOk);
  const S x = scalar<S>(300.25), y = scalar<S>(400.5);
  ASSERT_EQ(sf::correct_star(*store.active_unguarded(), o, x, y).status, sc::kStarOk);
  // Another table with the same CRC, activated: the old frame is refused.
  ASSERT_EQ(store.load_and_activate(b.data(), b.size()), sc::TableStatus::kOk);
  ASSERT_EQ(store.active_unguarded()->info.stored_crc, o.table_crc);
  const auto r = sf::correct_star(*store.active_unguarded(), o, x, y);
  EXPECT_EQ(r.status, sc::kStarNoTable);
  // The same bytes as before, loaded again: a new load, the old frame refused.
  ASSERT_EQ(store.load_and_activate(a.data(), a.size()), sc::TableStatus::kOk);
  EXPECT_EQ(sf::correct_star(*store.active_unguarded(), o, x, y).status, sc::kStarNoTable);
  sf::FrameOptics<S> fresh;
  ASSERT_EQ(sf::optics_at(*store.active_unguarded(), scalar<S>(30.0), fresh), sc::TableStatus::kOk);
  EXPECT_EQ(sf::correct_star(*store.active_unguarded(), fresh, x, y).status, sc::kStarOk);
}

}  // namespace

TEST(FrameOptics, FrameIsTiedToItsLoadNotToTheTableCrc) {
  expect_frame_tied_to_its_load<double>(sc::ScalarKind::kF64);
  expect_frame_tied_to_its_load<float>(sc::ScalarKind::kF32);
  expect_frame_tied_to_its_load<sf::FixedPx>(sc::ScalarKind::kFixed);
}

namespace {

template <typename S>
void expect_batch_and_frame_match_stars(const Bytes& b) {
  ASSERT_EQ(load<S>(b), sc::TableStatus::kOk);
  const auto& t = slot<S>();
  using Out = sf::CorrectedStar<S, typename sf::TableRepr<S>::Vec>;
  constexpr std::size_t kN = 1024;
  static S xs[kN], ys[kN];
  static Out out[kN];
  static sf::StarFrame<S, kN> frame;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-60.0, 1100.0);
  for (std::size_t k = 0; k < kN; ++k) {
    xs[k] = scalar<S>(u(rng));
    ys[k] = scalar<S>(u(rng));
  }
  xs[5] = scalar<S>(std::numeric_limits<double>::quiet_NaN());
  for (double t_c : {-30.0, 5.5, 61.0, 80.0}) {
    sf::FrameOptics<S> o;
    ASSERT_EQ(sf::optics_at(t, scalar<S>(t_c), o), sc::TableStatus::kOk);
    ASSERT_EQ(sf::correct_batch(t, o, xs, ys, kN, out), kN);
    ASSERT_EQ(sf::correct_frame(t, o, xs, ys, kN, frame), kN);
    for (std::size_t k = 0; k < kN; ++k) {
      const Out one = sf::correct_star(t, o, xs[k], ys[k]);
      ASSERT_TRUE(same_star<S>(out[k], one)) << k;
      Out f;
      f.x_px = frame.x_px[k];
      f.y_px = frame.y_px[k];
      f.v.x = frame.vx[k];
      f.v.y = frame.vy[k];
      f.v.z = frame.vz[k];
      f.status = static_cast<sc::StarStatus>(frame.status[k]);
      ASSERT_TRUE(same_star<S>(f, one)) << k << " at " << t_c;
      if (t_c < -25.0 || t_c > 65.0) {
        ASSERT_NE(one.status & sc::kStarTemperatureOutsideCalibration, 0);
      }
    }
  }
}

}  // namespace

TEST(FrameOptics, BatchAndFrameAreBitIdenticalToOneStarAtATime) {
  auto m = st::default_thermal_model();
  m.has_scurve = true;
  m.scurve = st::default_scurve_model().scurve;
  auto plain = st::default_thermal_model();
  if (std::numeric_limits<double>::has_quiet_NaN) {
    expect_batch_and_frame_match_stars<double>(st::pack(m, sc::ScalarKind::kF64));
    expect_batch_and_frame_match_stars<double>(st::pack(plain, sc::ScalarKind::kF64));
    expect_batch_and_frame_match_stars<float>(st::pack(m, sc::ScalarKind::kF32));
    expect_batch_and_frame_match_stars<float>(st::pack(plain, sc::ScalarKind::kF32));
  }
  expect_batch_and_frame_match_stars<sf::FixedPx>(st::pack(m, sc::ScalarKind::kFixed));
}

TEST(FrameOptics, FloatAndFixedAgreeWithDoubleAtSeveralTemperatures) {
  const auto m = st::without_cell_terms(st::default_thermal_model());
  static sf::CoefficientTable<double, 16, 16> td;
  static sf::CoefficientTable<float, 16, 16> tf;
  static sf::CoefficientTable<sf::FixedPx, 16, 16> tq;
  const Bytes b64 = st::pack(m, sc::ScalarKind::kF64), b32 = st::pack(m, sc::ScalarKind::kF32),
              bq = st::pack(m, sc::ScalarKind::kFixed);
  ASSERT_EQ(sf::decode_table(b64.data(), b64.size(), td), sc::TableStatus::kOk);
  ASSERT_EQ(sf::decode_table(b32.data(), b32.size(), tf), sc::TableStatus::kOk);
  ASSERT_EQ(sf::decode_table(bq.data(), bq.size(), tq), sc::TableStatus::kOk);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> ux(-0.5, m.width - 0.5), uy(-0.5, m.height - 0.5);
  for (double t_c : {-25.0, -7.5, 20.0, 44.0, 65.0, 90.0}) {
    sf::FrameOptics<double> od;
    sf::FrameOptics<float> of;
    sf::FrameOptics<sf::FixedPx> oq;
    ASSERT_EQ(sf::optics_at(td, t_c, od), sc::TableStatus::kOk);
    ASSERT_EQ(sf::optics_at(tf, static_cast<float>(t_c), of), sc::TableStatus::kOk);
    ASSERT_EQ(sf::optics_at(tq, sf::fixed_from_double<16>(t_c), oq), sc::TableStatus::kOk);
    double max_f = 0, max_q = 0, moved = 0;
    for (int k = 0; k < 50000; ++k) {
      const double x = ux(rng), y = uy(rng);
      const auto rd = sf::correct_star(td, od, x, y);
      const auto rf = sf::correct_star(tf, of, static_cast<float>(x), static_cast<float>(y));
      const auto rq = sf::correct_star(tq, oq, sf::fixed_from_double<16>(x), sf::fixed_from_double<16>(y));
      const auto r0 = sf::correct_star(td, x, y);
      const double vd[3] = {rd.v.x, rd.v.y, rd.v.z};
      const double v0[3] = {r0.v.x, r0.v.y, r0.v.z};
      const double vf[3] = {rf.v.x, rf.v.y, rf.v.z};
      const double vq[3] = {real(rq.v.x), real(rq.v.y), real(rq.v.z)};
      max_f = std::fmax(max_f, st::angle_arcsec(vd, vf));
      max_q = std::fmax(max_q, st::angle_arcsec(vd, vq));
      moved = std::fmax(moved, st::angle_arcsec(vd, v0));
      ASSERT_EQ(rd.status, rf.status);
      ASSERT_EQ(rd.status, rq.status);
    }
    std::printf("  %6.1f °C: float %.5f\", fixed %.5f\" from double; the temperature moves stars by up to %.2f\"\n", t_c,
                max_f, max_q, moved);
    EXPECT_LE(max_f, 0.02) << t_c;
    EXPECT_LE(max_q, 0.005) << t_c;
    if (t_c != 20.0) {
      EXPECT_GT(moved, 1.0) << "the model must matter at " << t_c;
    }
  }
}

TEST(FrameOptics, ScrubCoversTheTemperatureModel) {
  static sf::TableStore<double, 16, 16> store;
  const Bytes b = st::pack(st::default_thermal_model(), sc::ScalarKind::kF64);
  ASSERT_EQ(store.load_and_activate(b.data(), b.size()), sc::TableStatus::kOk);
  ASSERT_EQ(store.verify(), sc::TableStatus::kOk);
  starcal::flight::TableStoreFaultInjection::active_table(store)->thermal.d1[sc::thp::kF] += 1e-9;
  EXPECT_EQ(store.verify(), sc::TableStatus::kBadCrc);
}
