// decode_table() of every stored kind into every runtime scalar, and the
// three runtimes agreeing on one star; the decoder's statuses: dimensions out
// of range or above capacity, non-finite and out-of-range values, a folded
// mesh, an unbounded lookup, reserved bytes, the fixed-point premises.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <utility>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/cell_flags.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;
using sc::TableStatus;
using starcal::testing::default_model;
using starcal::testing::pack;

TEST(Smoke, DecodesEveryKindIntoEveryScalar) {
  const auto m = default_model();
  for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const auto bytes = pack(m, kind);
    ASSERT_FALSE(bytes.empty());
    static sf::CoefficientTable<double, 16, 16> td;
    static sf::CoefficientTable<float, 16, 16> tf;
    static sf::CoefficientTable<sf::FixedPx, 16, 16> tq;
    EXPECT_EQ(sf::decode_table(bytes.data(), bytes.size(), td), sc::TableStatus::kOk) << int(kind);
    EXPECT_EQ(sf::decode_table(bytes.data(), bytes.size(), tf), sc::TableStatus::kOk) << int(kind);
    EXPECT_EQ(sf::decode_table(bytes.data(), bytes.size(), tq), sc::TableStatus::kOk) << int(kind);
    const auto rd = sf::correct_star(td, 300.25, 700.5);
    const auto rf = sf::correct_star(tf, 300.25f, 700.5f);
    const auto rq = sf::correct_star(tq, sf::fixed_from_double<16>(300.25), sf::fixed_from_double<16>(700.5));
    EXPECT_NEAR(rd.x_px, rf.x_px, 1e-3);
    EXPECT_NEAR(rd.x_px, sf::to_double(rq.x_px), 1e-3);
    EXPECT_NEAR(rd.v.x, sf::to_double(rq.v.x), 1e-7);
  }
}

TEST(TableDecoder, DimensionsOutOfRangeAndAboveCapacity) {
  static sf::CoefficientTable<double, 12, 12> t;
  auto m = st::default_model();
  auto b = st::pack(m, sc::ScalarKind::kF64);
  for (std::uint16_t bad : {std::uint16_t{0}, std::uint16_t{1}, std::uint16_t{129}, std::uint16_t{65535}}) {
    auto c = b;
    sc::put_u16(c.data() + sc::hdr::kNx, bad);
    st::reseal(c);
    EXPECT_EQ(sf::decode_table(c.data(), c.size(), t), TableStatus::kDimensionOutOfRange) << bad;
    sc::put_u16(c.data() + sc::hdr::kNx, m.nx);
    sc::put_u16(c.data() + sc::hdr::kNy, bad);
    st::reseal(c);
    EXPECT_EQ(sf::decode_table(c.data(), c.size(), t), TableStatus::kDimensionOutOfRange) << bad;
  }
  // 14 x 10 nodes is a valid table but exceeds a 12 x 12 capacity.
  const auto big = st::pack(st::make_model(14, 10, st::MeshShape{0.01, 60.0, 0, 0, 0, 512, 512}, 3), sc::ScalarKind::kF64);
  EXPECT_EQ(sf::decode_table(big.data(), big.size(), t), TableStatus::kExceedsCapacity);
  static sf::CoefficientTable<double, 16, 16> t16;
  EXPECT_EQ(sf::decode_table(big.data(), big.size(), t16), TableStatus::kOk);
  // A size field larger than the buffer is never trusted.
  auto c = b;
  sc::put_u32(c.data() + sc::hdr::kTotalSize, 0xFFFFFFFFu);
  EXPECT_EQ(sf::decode_table(c.data(), c.size(), t), TableStatus::kTooShort);
  // Detector dimensions.
  c = b;
  sc::put_u16(c.data() + sc::hdr::kDetWidth, 2);
  st::reseal(c);
  EXPECT_EQ(sf::decode_table(c.data(), c.size(), t), TableStatus::kDimensionOutOfRange);
  EXPECT_EQ(sf::decode_table(nullptr, 100, t), TableStatus::kTooShort);
}

TEST(TableDecoder, ContentChecks) {
  static sf::CoefficientTable<double, 12, 12> td;
  static sf::CoefficientTable<float, 12, 12> tf;
  static sf::CoefficientTable<sf::FixedPx, 12, 12> tq;
  auto m = st::default_model();
  {
    auto mm = m;
    mm.rx[4] = std::numeric_limits<double>::quiet_NaN();
    auto b = st::pack(mm, sc::ScalarKind::kF64);
    ASSERT_TRUE(b.empty());  // the encoder refuses it
    b = st::pack(m, sc::ScalarKind::kF64);
    sc::put_f64(b.data() + 32 + 8 * (sc::sc::kRx + 4), std::numeric_limits<double>::quiet_NaN());
    st::reseal(b);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), td), TableStatus::kNonFinite);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), tq), TableStatus::kNonFinite);
  }
  {
    auto b = st::pack(m, sc::ScalarKind::kF64);
    sc::put_f64(b.data() + 32 + 8 * sc::sc::kRx, 1e300);  // absurd: every runtime refuses it
    st::reseal(b);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), td), TableStatus::kOutOfRange);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), tf), TableStatus::kOutOfRange);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), tq), TableStatus::kOutOfRange);
  }
  {
    auto b = st::pack(m, sc::ScalarKind::kF64);
    sc::put_f64(b.data() + 32 + 8 * sc::sc::kF, -5.0);
    st::reseal(b);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), td), TableStatus::kOutOfRange);
    b = st::pack(m, sc::ScalarKind::kF64);
    sc::put_f64(b.data() + 32 + 8 * sc::sc::kInvScale, 0.0);
    st::reseal(b);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), td), TableStatus::kOutOfRange);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), tq), TableStatus::kOutOfRange);
  }
  {  // a folded mesh
    auto mm = m;
    std::swap(mm.node_x[11], mm.node_x[12]);
    auto b = st::pack(mm, sc::ScalarKind::kF64);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), td), TableStatus::kBadMesh);
  }
  {  // a useless index guess
    auto mm = m;
    mm.guess[2] += 5.0;
    auto b = st::pack(mm, sc::ScalarKind::kF64);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), td), TableStatus::kLookupUnbounded);
  }
  {  // reserved, flags
    auto b = st::pack(m, sc::ScalarKind::kF64);
    b[sc::hdr::kReserved8] = 1;
    st::reseal(b);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), td), TableStatus::kReservedNonZero);
    b = st::pack(m, sc::ScalarKind::kF64);
    const auto g = sc::table_geometry(8, m.nx, m.ny);
    constexpr std::uint8_t kUnknownFlag = 0x10;
    static_assert((kUnknownFlag & sc::kCellFlagsKnown) == 0, "a bit no table may set");
    b[g.flags_offset + 3] = kUnknownFlag;
    st::reseal(b);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), td), TableStatus::kOutOfRange);
  }
  {  // fixed premises: a detector wider than the fixed path supports (the
     // mesh spans it, as a calibration's would)
    st::MeshShape shape;
    shape.spacing = 800.0;
    shape.cx = shape.cy = 4500.0;
    shape.distortion = 2e-9;
    auto mm = st::make_model(10, 10, shape, 1u);
    mm.width = mm.height = 9000;
    mm.f = 14000;
    mm.x0 = mm.centre_x = 4500.0;
    mm.y0 = mm.centre_y = 4500.0;
    mm.inv_scale = 1.0 / 6000;
    auto b = st::pack(mm, sc::ScalarKind::kF64);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), td), TableStatus::kOk);
    EXPECT_EQ(sf::decode_table(b.data(), b.size(), tq), TableStatus::kOutOfRange);
  }
}

// The header's lookup_steps is reserved (docs/table-format.md): the cell walk
// takes up to common::kMaxLookupSteps steps whatever the table records, so a
// table recording 1 corrects every star exactly as the same table recording 3.
TEST(TableDecoder, LookupStepsFieldDoesNotBoundTheWalk) {
  auto m3 = st::default_model();
  m3.guess[2] += 1.6;  // the index guess one to two cells off: the walk takes more than one step
  m3.guess[5] += 1.6;
  auto m1 = m3;
  m1.lookup_steps = 1;
  const auto b3 = st::pack(m3, sc::ScalarKind::kF64);
  const auto b1 = st::pack(m1, sc::ScalarKind::kF64);
  ASSERT_FALSE(b3.empty());
  ASSERT_FALSE(b1.empty());
  static sf::CoefficientTable<double, 16, 16> t3, t1;
  ASSERT_EQ(sf::decode_table(b3.data(), b3.size(), t3), TableStatus::kOk);
  ASSERT_EQ(sf::decode_table(b1.data(), b1.size(), t1), TableStatus::kOk);
  EXPECT_EQ(t1.info.lookup_steps, 1u);
  std::size_t in_mesh = 0;
  for (double y = 3.25; y < 1020.0; y += 17.5) {
    for (double x = 2.75; x < 1020.0; x += 17.5) {
      const auto a = sf::correct_star(t3, x, y);
      const auto b = sf::correct_star(t1, x, y);
      ASSERT_EQ(a.status, b.status) << x << ", " << y;
      ASSERT_EQ(a.v.x, b.v.x) << x << ", " << y;
      ASSERT_EQ(a.v.y, b.v.y) << x << ", " << y;
      ASSERT_EQ(a.v.z, b.v.z) << x << ", " << y;
      in_mesh += (a.status & sc::kStarExtrapolated) == 0u ? 1u : 0u;
    }
  }
  EXPECT_GT(in_mesh, 1000u);
}

// The floating runtimes read a stored f64 or f32 from its bits
// (FieldCodec::real on a StoredRef) instead of decoding mant·2^exp and
// assembling the same value again: the same status and the same bits of the
// field as the decode, for random bit patterns (zeros of both signs,
// subnormals, infinities, NaNs and values around the limits included).
template <typename T>
void expect_field_from_bits_is_decoded(std::uint32_t seed) {
  using Codec = sf::detail::FieldCodec<T>;
  std::mt19937_64 rng(seed);
  const double edges[] = {0.0, -0.0, 512.0, -512.0, std::nextafter(512.0, 1e9), 32767.0, 32768.0, 5e-324,
                          std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(),
                          1e-40, 3.4e38, 1e300};
  for (int k = 0; k < 100000; ++k) {
    std::uint8_t b[8] = {};
    const bool f64 = k % 2 == 0;
    if (k < 26) {
      const double v = edges[k / 2];
      if (f64) sc::put_f64(b, v);
      else sc::put_f32(b, static_cast<float>(v));
    } else {
      const std::uint64_t u = rng();
      const std::uint64_t e = (u >> 8) % 3u == 0u ? u : (u & 0x800FFFFFFFFFFFFFull) | (std::uint64_t{0x3F0 + u % 40u} << 52);
      if (f64) sc::put_u64(b, e);
      else sc::put_u32(b, static_cast<std::uint32_t>(e >> 32));
    }
    const sf::detail::StoredRef r{b, f64 ? sc::ScalarKind::kF64 : sc::ScalarKind::kF32, 0};
    T fast{}, slow{};
    ASSERT_EQ(Codec::px(r, fast), Codec::px(r.number(), slow)) << k;
    ASSERT_EQ(std::memcmp(&fast, &slow, sizeof(T)), 0) << k;
    ASSERT_EQ(Codec::cell_coef(r, fast), Codec::cell_coef(r.number(), slow)) << k;
    ASSERT_EQ(std::memcmp(&fast, &slow, sizeof(T)), 0) << k;
  }
}

TEST(TableDecoder, FloatingFieldsFromTheStoredBitsAreTheDecodedOnes) {
  expect_field_from_bits_is_decoded<double>(7u);
  expect_field_from_bits_is_decoded<float>(8u);
}
