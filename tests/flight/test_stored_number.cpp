// The exact decoding of stored scalars (stored_number.hpp) against plain
// definitions: number_to_double against std::ldexp, stored_finite against
// the full decode, number_to_fixed_raw against its first form, and
// fx::bit_length (which they use) against counting the bits one by one. Over
// random bit patterns of every stored kind, with the edges (zero, signed
// zero, subnormals, infinities, NaNs, the limits of the fixed range) added.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "starcal/common/byte_order.hpp"
#include "starcal/flight/stored_number.hpp"

namespace sf = starcal::flight;
namespace sd = starcal::flight::detail;
namespace sc = starcal::common;

namespace {

int bit_length_by_halving(std::uint64_t v) {
  int n = 0;
  while (v != 0u) {
    v >>= 1;
    ++n;
  }
  return n;
}

std::uint64_t bits_of(double d) {
  std::uint64_t u = 0;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

/// Random f64 bit patterns biased towards the interesting exponents.
std::uint64_t random_f64_bits(std::mt19937_64& rng) {
  const std::uint64_t u = rng();
  switch (rng() % 6u) {
    case 0: return u & 0x800FFFFFFFFFFFFFull;                                 // zero or subnormal
    case 1: return u | 0x7FF0000000000000ull;                                 // infinity or NaN
    case 2: return (u & 0x800FFFFFFFFFFFFFull) | (std::uint64_t{1} << 52);    // smallest normals
    case 3: return (u & 0x800FFFFFFFFFFFFFull) | (std::uint64_t{0x3F0 + rng() % 32u} << 52);  // |v| ~ 1e-4..1e5
    default: return u;
  }
}

TEST(StoredNumber, BitLengthCountsTheBits) {
  std::mt19937_64 rng(7u);
  for (int k = 0; k < 64; ++k) {
    const std::uint64_t p = std::uint64_t{1} << k;
    EXPECT_EQ(sf::fx::bit_length(p), k + 1);
    EXPECT_EQ(sf::fx::bit_length(p - 1u), k);
  }
  EXPECT_EQ(sf::fx::bit_length(~std::uint64_t{0}), 64);
  static_assert(sf::fx::bit_length(0u) == 0 && sf::fx::bit_length(5u) == 3, "constexpr");
  for (int k = 0; k < 20000; ++k) {
    const std::uint64_t v = rng() >> (rng() % 64u);
    ASSERT_EQ(sf::fx::bit_length(v), bit_length_by_halving(v)) << v;
  }
}

TEST(StoredNumber, DoubleIsLdexpOfTheParts) {
  std::mt19937_64 rng(11u);
  for (int k = 0; k < 200000; ++k) {
    const sd::StoredNumber n = sd::number_from_f64_bits(random_f64_bits(rng));
    if (!n.finite) continue;
    const double want = std::ldexp(static_cast<double>(n.mant), n.exp);
    ASSERT_EQ(bits_of(sd::number_to_double(n)), bits_of(want + 0.0)) << n.mant << " * 2^" << n.exp;
  }
  for (int k = 0; k < 100000; ++k) {  // f32 and fixed parts
    const sd::StoredNumber a = sd::number_from_f32_bits(static_cast<std::uint32_t>(rng()));
    if (a.finite) {
      ASSERT_EQ(bits_of(sd::number_to_double(a)), bits_of(std::ldexp(static_cast<double>(a.mant), a.exp) + 0.0));
    }
    const sd::StoredNumber b = sd::number_from_fixed(static_cast<std::int32_t>(rng()), static_cast<std::int32_t>(rng() % 32u));
    ASSERT_EQ(bits_of(sd::number_to_double(b)), bits_of(std::ldexp(static_cast<double>(b.mant), b.exp) + 0.0));
  }
  // A stored -0 decodes as +0, as before: the sign of zero never reaches a table.
  EXPECT_EQ(bits_of(sd::number_to_double(sd::number_from_f64_bits(0x8000000000000000ull))), 0u);
}

TEST(StoredNumber, FiniteFromTheExponentAlone) {
  std::mt19937_64 rng(13u);
  std::uint8_t b[8];
  for (int k = 0; k < 100000; ++k) {
    const std::uint64_t u = random_f64_bits(rng);
    sc::put_u64(b, u);
    ASSERT_EQ(sd::stored_finite(b, sc::ScalarKind::kF64), sd::read_stored(b, sc::ScalarKind::kF64, 0).finite) << u;
    const std::uint32_t w = static_cast<std::uint32_t>(u >> 32) | (k % 3 == 0 ? 0x7F800000u : 0u);
    sc::put_u32(b, w);
    ASSERT_EQ(sd::stored_finite(b, sc::ScalarKind::kF32), sd::read_stored(b, sc::ScalarKind::kF32, 0).finite) << w;
    ASSERT_TRUE(sd::stored_finite(b, sc::ScalarKind::kFixed));
  }
  sc::put_u64(b, 0x7FF0000000000000ull);
  EXPECT_FALSE(sd::stored_finite(b, sc::ScalarKind::kF64));
}

TEST(StoredNumber, WithinIsTheExactDoubleComparison) {
  std::mt19937_64 rng(19u);
  const std::int64_t limits[7] = {0, 1, 256, 512, 16384, 32767, sf::fx::kI32Max};
  for (int k = 0; k < 200000; ++k) {
    sd::StoredNumber n = sd::number_from_f64_bits(random_f64_bits(rng));
    if (k % 3 == 1) n = sd::number_from_f32_bits(static_cast<std::uint32_t>(rng()));
    if (k % 3 == 2) n = sd::number_from_fixed(static_cast<std::int32_t>(rng()), static_cast<std::int32_t>(rng() % 32u));
    if (!n.finite) continue;
    const std::int64_t lim = limits[rng() % 7u];
    const double d = sd::number_to_double(n), l = static_cast<double>(lim);
    ASSERT_EQ(sd::number_within(n, lim), d <= l && d >= -l) << n.mant << " * 2^" << n.exp << " limit " << lim;
  }
  // On the limit itself, and one unit of the last place either side of it.
  for (const std::int64_t lim : limits) {
    const double l = static_cast<double>(lim);
    for (const double d : {l, std::nextafter(l, 0.0), std::nextafter(l, 1e300), -l, -std::nextafter(l, 1e300)}) {
      const sd::StoredNumber n = sd::number_from_f64_bits(bits_of(d));
      EXPECT_EQ(sd::number_within(n, lim), d <= l && d >= -l) << d << " limit " << lim;
    }
  }
}

/// number_to_fixed_raw as it was written first: the overflow test counts
/// the bits (bit_length_by_halving) instead of comparing with 2^(62 - s).
bool fixed_reference(const sd::StoredNumber& n, std::int32_t q, std::int64_t max_abs, std::int64_t& out) {
  out = 0;
  if (!n.finite) return false;
  if (n.mant == 0) return true;
  const std::int32_t s = n.exp + q;
  const std::uint64_t mag = static_cast<std::uint64_t>(n.mant < 0 ? -n.mant : n.mant);
  std::int64_t v = 0;
  if (s >= 0) {
    if (bit_length_by_halving(mag) + s > 62) return false;
    v = n.mant * sf::fx::pow2(s);
  } else if (s < -62) {
    v = 0;
  } else {
    v = sf::fx::round_shift(n.mant, -s);
  }
  if (v > max_abs || v < -max_abs) return false;
  out = v;
  return true;
}

TEST(StoredNumber, FixedRawIsTheRoundedValue) {
  std::mt19937_64 rng(17u);
  const std::int64_t limits[3] = {sf::fx::kI32Max, std::int64_t{512} << 20, std::int64_t{1} << 61};
  for (int k = 0; k < 200000; ++k) {
    sd::StoredNumber n = sd::number_from_f64_bits(random_f64_bits(rng));
    if (k % 4 == 1) n = sd::number_from_f32_bits(static_cast<std::uint32_t>(rng()));
    if (k % 4 == 2) n = sd::number_from_fixed(static_cast<std::int32_t>(rng()), static_cast<std::int32_t>(rng() % 32u));
    const std::int32_t q = static_cast<std::int32_t>(rng() % 40u);
    const std::int64_t max_abs = limits[rng() % 3u];
    std::int64_t got = 0, want = 0;
    const bool ok = sd::number_to_fixed_raw(n, q, max_abs, got);
    ASSERT_EQ(ok, fixed_reference(n, q, max_abs, want)) << n.mant << " * 2^" << n.exp << " q " << q;
    ASSERT_EQ(got, want) << n.mant << " * 2^" << n.exp << " q " << q;
  }
}

// The in-place conversion the load's checks use (stored_to_fixed_raw)
// against decoding the StoredNumber first, from the stored bytes of every
// kind, for every Q the checks use and beyond.
TEST(StoredNumber, FixedRawInPlaceIsTheDecodedOne) {
  std::mt19937_64 rng(23u);
  const std::int64_t limits[3] = {sf::fx::kI32Max, std::int64_t{512} << 20, std::int64_t{1} << 61};
  for (int k = 0; k < 200000; ++k) {
    std::uint8_t bytes[8] = {};
    const sc::ScalarKind kind = k % 3 == 0 ? sc::ScalarKind::kF64 : (k % 3 == 1 ? sc::ScalarKind::kF32 : sc::ScalarKind::kFixed);
    if (kind == sc::ScalarKind::kF64) sc::put_u64(bytes, random_f64_bits(rng));
    if (kind != sc::ScalarKind::kF64) sc::put_u32(bytes, static_cast<std::uint32_t>(rng()));
    const std::int32_t q_in = static_cast<std::int32_t>(rng() % 32u);
    const std::int32_t q = static_cast<std::int32_t>(rng() % 40u);
    const std::int64_t max_abs = limits[rng() % 3u];
    std::int64_t got = -1, want = -1;
    const bool ok = sd::stored_to_fixed_raw(bytes, kind, q_in, q, max_abs, got);
    ASSERT_EQ(ok, sd::number_to_fixed_raw(sd::read_stored(bytes, kind, q_in), q, max_abs, want)) << k;
    ASSERT_EQ(got, want) << k;
  }
}

}  // namespace
