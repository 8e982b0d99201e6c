// 32-bit fixed-point arithmetic for processors without an FPU (Cortex-M3).
//
// Fixed<Q> holds value = raw * 2^-Q in an int32_t. Products and quotients go
// through 64-bit intermediates, round to nearest (ties away from zero) and
// saturate to the int32 range instead of wrapping. Nothing here touches float
// or double: on a soft-float target the fixed path links no floating-point
// library code (host-only conversions live in fixed_convert.hpp).
//
// Shifts: left shifts of negative values are undefined in C++17, so scaling up
// multiplies by a power of two instead; right shifts of negative values are
// implementation-defined, and every supported compiler (g++, clang++,
// arm-none-eabi-g++) defines them as arithmetic, which static_assert checks.
#pragma once

#include <cstdint>

namespace starcal::flight {

static_assert((-8 >> 1) == -4, "arithmetic right shift of negative integers expected");

namespace fx {

inline constexpr std::int64_t kI32Max = 2147483647LL;
inline constexpr std::int64_t kI32Min = -2147483648LL;

/// Clamps a 64-bit value into the int32 range.
constexpr std::int32_t saturate_i32(std::int64_t v) {
  return static_cast<std::int32_t>(v > kI32Max ? kI32Max : (v < kI32Min ? kI32Min : v));
}

constexpr std::int64_t clamp_i64(std::int64_t v, std::int64_t lo, std::int64_t hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

/// 2^s as int64 (0 <= s <= 62).
constexpr std::int64_t pow2(int s) { return static_cast<std::int64_t>(1) << s; }

/// round(v / 2^s) to nearest, ties towards +infinity, for 1 <= s <= 62
/// (s <= 0 returns v): one add and one arithmetic shift, branch-free, which
/// matters on the per-star path (~40 of these per star).
constexpr std::int64_t round_shift(std::int64_t v, int s) {
  if (s <= 0) return v;
  return (v + pow2(s - 1)) >> s;
}

/// Number of significant bits of a non-negative value (0 for 0): a binary
/// search in six halvings, not a loop of up to 64 shifts (the table load
/// calls it for each of its stored numbers).
constexpr int bit_length(std::uint64_t v) {
  int n = 0;
  for (int half = 32; half > 0; half /= 2) {  // bounded: six steps
    if ((v >> half) != 0u) {
      v >>= half;
      n += half;
    }
  }
  return n + static_cast<int>(v);  // v is now 0 or 1
}

/// floor(sqrt(v)) for any 64-bit value: the digit-by-digit method, exactly
/// 32 iterations (constant time, no division, no float).
constexpr std::uint32_t isqrt_u64(std::uint64_t v) {
  std::uint64_t rem = v;
  std::uint64_t root = 0;
  std::uint64_t bit = static_cast<std::uint64_t>(1) << 62;
  for (int k = 0; k < 32; ++k) {
    if (rem >= root + bit) {
      rem -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return static_cast<std::uint32_t>(root);
}

/// a·b exactly, from two 32-bit operands: one SMULL/UMULL on a 32-bit core
/// (a product of two int64 operands costs it three multiplies and the adds).
constexpr std::int64_t mul_i32(std::int32_t a, std::int32_t b) { return static_cast<std::int64_t>(a) * b; }
constexpr std::uint64_t mul_u32(std::uint32_t a, std::uint32_t b) { return static_cast<std::uint64_t>(a) * b; }

/// round_shift by a compile-time shift: on a 32-bit core a constant 64-bit
/// shift is three instructions, a variable one about eight.
template <int S>
constexpr std::int64_t round_shift_c(std::int64_t v) {
  static_assert(S >= 1 && S <= 62, "round_shift_c: 1 <= S <= 62");
  return (v + pow2(S - 1)) >> S;
}
/// round(a·b / 2^S) for 32-bit operands (one multiply, one rounding).
template <int S>
constexpr std::int64_t mul_round(std::int32_t a, std::int32_t b) {
  return round_shift_c<S>(mul_i32(a, b));
}
/// The same for non-negative operands, unsigned (the result must fit in 63 bits).
template <int S>
constexpr std::uint64_t mul_round_u(std::uint32_t a, std::uint32_t b) {
  return (mul_u32(a, b) + (static_cast<std::uint64_t>(1) << (S - 1))) >> S;
}

/// v, as a 32-bit register the optimiser knows nothing more about. Where a
/// value was clamped into the int32 range in 64-bit arithmetic, GCC 12 drops
/// the narrowing (the value is unchanged) and then multiplies it as a 64-bit
/// operand: three multiplies instead of one SMULL on a 32-bit core. Passing
/// it through here keeps the product a 32 x 32 -> 64 one. No code of its own;
/// on a 64-bit processor (one multiply either way) it does nothing at all,
/// so as not to stand in the optimiser's way there.
inline std::int32_t word(std::int32_t v) {
#if defined(__GNUC__) && defined(__SIZEOF_POINTER__) && __SIZEOF_POINTER__ == 4
  __asm__("" : "+r"(v));
#endif
  return v;
}

/// n^-1/2 at n = 1 + k/8, k = 0..16, in Q30 (the chord knots of rsqrt_q30).
/// At namespace scope, not in the function: a local array would be copied
/// onto the stack at every call (a few hundred instructions on a Cortex-M3).
inline constexpr std::int32_t kRsqrtKnot[17] = {1073741824, 1012333500, 960383883, 915690104, 876706528,
                                                842312387,  811672525,  784150157, 759250125, 736580814,
                                                715827883,  696735698,  679093957, 662727842, 647490682,
                                                633258380,  619925131};

/// 1/sqrt(n) for n in [1, 3] given in Q30 (raw in [2^30, 3*2^30]); result in
/// Q30, in [0.577, 1]. A 16-segment chord start (relative error <= 1.5e-3)
/// and two Newton steps y <- y(3 - n y^2)/2 (error 1.5e-3 -> 3.3e-6 ->
/// 1.6e-11) leave only the Q30 rounding (~1e-9). Multiplies only: no
/// division, constant time. Out-of-domain inputs are clamped into [1, 3].
/// Every operand is a 32-bit word (n, y and 3 - n·y² are positive and below
/// 2^32), so each product is one 32 x 32 -> 64 multiply.
constexpr std::int32_t rsqrt_q30(std::int64_t n_in) {
  constexpr std::uint32_t kOne = 1073741824u;  // 1.0 in Q30
  const std::uint32_t n = static_cast<std::uint32_t>(clamp_i64(n_in, kOne, 3 * static_cast<std::int64_t>(kOne)));
  const std::uint32_t off = n - kOne;            // [0, 2^31]
  std::uint32_t seg = off >> 27;                 // segment width 1/8 = 2^27
  if (seg > 15u) seg = 15u;
  const std::int32_t frac = static_cast<std::int32_t>(off - (seg << 27));  // [0, 2^27]
  const std::int32_t y0 = kRsqrtKnot[seg];
  const std::int32_t y1 = kRsqrtKnot[seg + 1u];
  std::uint32_t y = static_cast<std::uint32_t>(y0 + static_cast<std::int32_t>(mul_round<27>(y1 - y0, frac)));
  for (int k = 0; k < 2; ++k) {
    const std::uint32_t y2 = static_cast<std::uint32_t>(mul_round_u<30>(y, y));   // <= 2^30
    const std::uint32_t ny2 = static_cast<std::uint32_t>(mul_round_u<30>(n, y2)); // ~ 2^30, < 3*2^30
    y = static_cast<std::uint32_t>(mul_round_u<31>(y, 3u * kOne - ny2));
  }
  return saturate_i32(static_cast<std::int64_t>(y));
}

}  // namespace fx

/// value = raw * 2^-Q, 32-bit, saturating.
template <int Q>
class Fixed {
  static_assert(Q >= 0 && Q <= 30, "Fixed<Q>: 0 <= Q <= 30");

 public:
  using Raw = std::int32_t;
  static constexpr int kFracBits = Q;

  constexpr Fixed() = default;

  static constexpr Fixed from_raw(std::int32_t raw) {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  /// Saturating conversion from an integer.
  static constexpr Fixed from_int(std::int32_t v) {
    return from_raw(fx::saturate_i32(static_cast<std::int64_t>(v) * fx::pow2(Q)));
  }
  static constexpr Fixed max() { return from_raw(2147483647); }
  static constexpr Fixed lowest() { return from_raw(-2147483647 - 1); }
  static constexpr Fixed epsilon() { return from_raw(1); }

  constexpr std::int32_t raw() const { return raw_; }

  friend constexpr Fixed operator+(Fixed a, Fixed b) {
    return from_raw(fx::saturate_i32(static_cast<std::int64_t>(a.raw_) + b.raw_));
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) {
    return from_raw(fx::saturate_i32(static_cast<std::int64_t>(a.raw_) - b.raw_));
  }
  friend constexpr Fixed operator-(Fixed a) { return from_raw(fx::saturate_i32(-static_cast<std::int64_t>(a.raw_))); }
  /// 64-bit product, rounded to nearest, saturated.
  friend constexpr Fixed operator*(Fixed a, Fixed b) {
    return from_raw(fx::saturate_i32(fx::round_shift(static_cast<std::int64_t>(a.raw_) * b.raw_, Q)));
  }
  /// Rounded quotient; division by zero saturates towards the dividend's sign.
  friend constexpr Fixed operator/(Fixed a, Fixed b) {
    if (b.raw_ == 0) return a.raw_ >= 0 ? max() : lowest();
    const std::int64_t n = static_cast<std::int64_t>(a.raw_) * fx::pow2(Q);
    const std::int64_t d = b.raw_;
    const std::int64_t q = ((n < 0) != (d < 0)) ? (n - d / 2) / d : (n + d / 2) / d;
    return from_raw(fx::saturate_i32(q));
  }
  Fixed& operator+=(Fixed b) { return *this = *this + b; }
  Fixed& operator-=(Fixed b) { return *this = *this - b; }
  Fixed& operator*=(Fixed b) { return *this = *this * b; }

  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw_ >= b.raw_; }

  /// Changes the Q format with rounding and saturation.
  template <int Q2>
  constexpr Fixed<Q2> as() const {
    if constexpr (Q2 >= Q) {
      return Fixed<Q2>::from_raw(fx::saturate_i32(static_cast<std::int64_t>(raw_) * fx::pow2(Q2 - Q)));
    } else {
      return Fixed<Q2>::from_raw(fx::saturate_i32(fx::round_shift(raw_, Q - Q2)));
    }
  }

 private:
  std::int32_t raw_ = 0;
};

/// sqrt of a non-negative value (negative -> 0), integer square root of the
/// value scaled by 2^Q: sqrt(raw * 2^-Q) = sqrt(raw * 2^Q) * 2^-Q.
template <int Q>
constexpr Fixed<Q> sqrt(Fixed<Q> a) {
  if (a.raw() <= 0) return Fixed<Q>{};
  const std::uint64_t scaled = static_cast<std::uint64_t>(a.raw()) << Q;
  const std::uint32_t r = fx::isqrt_u64(scaled);
  return Fixed<Q>::from_raw(fx::saturate_i32(static_cast<std::int64_t>(r)));
}

/// The runtime's fixed-point scalar: pixel quantities in Q16 (range +-32768 px,
/// resolution 1.5e-5 px). Star vector components come out in Fixed<30>.
using FixedPx = Fixed<16>;
using FixedUnit = Fixed<30>;

}  // namespace starcal::flight
