// The RAM scrub's checksum of a decoded table (TableStore::verify): two exact
// running sums of its 32-bit words, a = Σ w_i and b = Σ a_i (Fletcher's
// construction without the modulus). a is kept in 64 bits and b in 96, so
// that neither wraps for up to kMaxWords words (64 MB; the largest decoded
// table, 128 x 128 nodes in double, is a few megabytes). b's top bits are
// carried once per block of kBlock words: within a block the words' part of
// b starts from 0 and stays below kBlock·2^56 < 2^63.
//
// Why not the CRC-32 of the file format: the scrub reads the whole decoded
// table (tens of kilobytes, mostly the lookup grid) at every load and at
// every scrub. A slice-by-4 CRC takes four table lookups and their index
// arithmetic per word; these sums take a load and four adds (on a
// Cortex-M7, 116 160 against 55 360 instructions for the golden f64
// table's pass: the cost probe's load stages).
// What an upset can do is still caught without exception:
//   - any change within one word changes a (its word's delta is not 0);
//   - any change of two words i < j changes a or b: a is unchanged only if
//     the deltas cancel (d_j = -d_i), and then b changes by d_i·(j - i),
//     which is not 0 and, the sums being exact, does not wrap to 0;
// so every upset of one or two bits, every burst of up to 33 bits and every
// change confined to two words is detected (tests/flight/test_scrub_sum.cpp
// checks single and double bit flips at random places). Three or more
// changed words can cancel (d, -2d, d in consecutive words), as some
// patterns of four or more flipped bits can under a CRC.
//
// The words are assembled from the bytes in little-endian order, so the sums
// are the same on every processor. A run of bytes that is not a multiple of
// four adds its last bytes one at a time, each as a word of its own.
#pragma once

#include <cstddef>
#include <cstdint>

namespace starcal::flight {

struct ScrubSum {
  std::uint64_t a = 0;
  std::uint64_t b = 0;     ///< the low 64 bits of b
  std::uint32_t b_hi = 0;  ///< its bits 64..95

  /// Words the sums are exact for: a < 2^56.
  static constexpr std::uint64_t kMaxWords = std::uint64_t{1} << 24;
  /// Words between two carries into b_hi.
  static constexpr std::size_t kBlock = 128u;

  /// Adds `len` bytes from p.
  void add(const std::uint8_t* p, std::size_t len) {
    const std::size_t words = len / 4u;
    std::size_t w = 0;
    while (w < words) {  // bounded by len: at least one word per pass
      const std::size_t end = words - w > kBlock ? w + kBlock : words;
      std::uint64_t sa = a, part = 0;
      // Four words per step: the loop's compare and branch once per four
      // (on a Cortex-M7 a word is then a load and four adds).
      for (; w + 4u <= end; w += 4u) {
        const std::uint8_t* q = p + 4u * w;
        sa += word(q);
        part += sa;
        sa += word(q + 4u);
        part += sa;
        sa += word(q + 8u);
        part += sa;
        sa += word(q + 12u);
        part += sa;
      }
      for (; w < end; ++w) {  // at most three
        sa += word(p + 4u * w);
        part += sa;
      }
      a = sa;
      carry_into_b(part);
    }
    if (4u * words == len) return;  // most runs: whole numbers of words
    std::uint64_t part = 0;
    for (std::size_t k = 4u * words; k < len; ++k) {  // at most three
      a += p[k];
      part += a;
    }
    carry_into_b(part);
  }

  friend bool operator==(const ScrubSum& x, const ScrubSum& y) { return x.a == y.a && x.b == y.b && x.b_hi == y.b_hi; }
  friend bool operator!=(const ScrubSum& x, const ScrubSum& y) { return !(x == y); }

 private:
  static std::uint32_t word(const std::uint8_t* q) {
    return static_cast<std::uint32_t>(q[0]) | (static_cast<std::uint32_t>(q[1]) << 8) |
           (static_cast<std::uint32_t>(q[2]) << 16) | (static_cast<std::uint32_t>(q[3]) << 24);
  }
  void carry_into_b(std::uint64_t part) {
    b += part;
    b_hi += b < part ? 1u : 0u;  // the carry out of the low 64 bits
  }
};

}  // namespace starcal::flight
