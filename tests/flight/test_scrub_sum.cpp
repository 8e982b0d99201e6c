// The RAM scrub's checksum (scrub_sum.hpp): the sums are exact (checked
// against 128-bit arithmetic), the same for any split of the same bytes into
// runs of whole words, and every flip of one or two bits anywhere in a
// buffer of the size of a decoded table changes them, as the header argues.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "starcal/flight/scrub_sum.hpp"

namespace sf = starcal::flight;

namespace {

std::vector<std::uint8_t> random_bytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> b(n);
  for (auto& v : b) v = static_cast<std::uint8_t>(rng());
  return b;
}

sf::ScrubSum sum_of(const std::vector<std::uint8_t>& b) {
  sf::ScrubSum s;
  s.add(b.data(), b.size());
  return s;
}

}  // namespace

/// An unsigned 128-bit counter from two 64-bit halves (unsigned __int128 is
/// not there on every target the tests run on).
struct Wide {
  std::uint64_t lo = 0, hi = 0;
  void add(const Wide& v) {
    lo += v.lo;
    hi += v.hi + (lo < v.lo ? 1u : 0u);
  }
};

// a = Σ w_i, b = Σ a_i over the little-endian words, the tail bytes one by
// one: computed here the slow way, in 128 bits. The last buffer, all ones,
// takes b past 2^64: its bits 64..95 must carry.
TEST(ScrubSum, SumsAreExactAndLittleEndian) {
  std::vector<std::vector<std::uint8_t>> cases;
  for (std::size_t n : {0u, 1u, 3u, 4u, 5u, 15u, 16u, 17u, 1021u, 65536u}) {
    cases.push_back(random_bytes(n, static_cast<std::uint32_t>(n) + 7u));
  }
  cases.emplace_back(4u * 100000u + 3u, std::uint8_t{0xFF});
  for (const auto& b : cases) {
    const std::size_t n = b.size();
    Wide a, s;
    std::size_t k = 0;
    for (; k + 4u <= n; k += 4u) {
      a.add(Wide{static_cast<std::uint32_t>(b[k] | (b[k + 1] << 8) | (b[k + 2] << 16) | (std::uint32_t{b[k + 3]} << 24)), 0});
      s.add(a);
    }
    for (; k < n; ++k) {
      a.add(Wide{b[k], 0});
      s.add(a);
    }
    const sf::ScrubSum got = sum_of(b);
    EXPECT_EQ(a.hi, 0u) << n;
    EXPECT_EQ(got.a, a.lo) << n;
    EXPECT_EQ(got.b, s.lo) << n;
    EXPECT_EQ(got.b_hi, s.hi) << n;
  }
  EXPECT_GT(sum_of(cases.back()).b_hi, 0u);
}

// Runs of whole words may be split anywhere: the sums carry over.
TEST(ScrubSum, SplittingRunsOfWholeWordsChangesNothing) {
  const auto b = random_bytes(4000, 3u);
  const sf::ScrubSum whole = sum_of(b);
  for (std::size_t cut : {0u, 4u, 16u, 20u, 1000u, 3996u, 4000u}) {
    sf::ScrubSum s;
    s.add(b.data(), cut);
    s.add(b.data() + cut, b.size() - cut);
    EXPECT_EQ(s, whole) << cut;
  }
}

// Single-bit flips at every seventh bit (every position in a word and in a
// byte), and 3000 random double-bit flips (within 32 bits, within 64 bits and
// anywhere), in 8 KB, are all seen.
TEST(ScrubSum, EveryFlipOfOneOrTwoBitsIsSeen) {
  auto b = random_bytes(8u * 1024u, 11u);
  const sf::ScrubSum before = sum_of(b);
  std::size_t missed = 0;
  for (std::size_t bit = 0; bit < 8u * b.size(); bit += 7u) {  // every 7th bit: all positions mod 32 and 8
    b[bit / 8u] ^= static_cast<std::uint8_t>(1u << (bit % 8u));
    missed += sum_of(b) == before ? 1u : 0u;
    b[bit / 8u] ^= static_cast<std::uint8_t>(1u << (bit % 8u));
  }
  std::mt19937_64 rng(5);
  for (int k = 0; k < 3000; ++k) {
    const std::uint64_t total = 8u * b.size();
    const std::uint64_t p = rng() % total;
    const std::uint64_t reach = k % 3 == 0 ? 32u : (k % 3 == 1 ? 64u : total);
    const std::uint64_t q = (p + 1u + rng() % (reach - 1u)) % total;
    for (std::uint64_t bit : {p, q}) b[static_cast<std::size_t>(bit / 8u)] ^= static_cast<std::uint8_t>(1u << (bit % 8u));
    missed += sum_of(b) == before ? 1u : 0u;
    for (std::uint64_t bit : {p, q}) b[static_cast<std::size_t>(bit / 8u)] ^= static_cast<std::uint8_t>(1u << (bit % 8u));
  }
  // The worst pair for a wrapping sum: bit 31 of two words an even number of
  // words apart (a modulo 2^32 would not change; a exact does).
  for (std::size_t w : {0u, 2u, 100u}) {
    b[3] ^= 0x80u;
    b[4u * (w + 2u) + 3u] ^= 0x80u;
    missed += sum_of(b) == before ? 1u : 0u;
    b[3] ^= 0x80u;
    b[4u * (w + 2u) + 3u] ^= 0x80u;
  }
  EXPECT_EQ(missed, 0u);
  EXPECT_EQ(sum_of(b), before);
}
