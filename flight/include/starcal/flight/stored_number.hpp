// Exact decoding of one stored table scalar (f64, f32 or fixed with its Q)
// into value = mant * 2^exp, and its conversion to each runtime
// representation. Working from the integer bit pattern lets any stored kind
// load into any runtime scalar, and lets the fixed-point runtime load an f64
// table without a single floating-point instruction.
#pragma once

#include <cmath>
#include <cstdint>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/flight/fixed.hpp"

namespace starcal::flight {

/// value = mant * 2^exp exactly; |mant| < 2^53.
struct StoredNumber {
  std::int64_t mant = 0;
  std::int32_t exp = 0;
  bool finite = true;
};

inline StoredNumber number_from_f64_bits(std::uint64_t u) {
  StoredNumber n;
  const bool neg = (u >> 63) != 0u;
  const std::int32_t e = static_cast<std::int32_t>((u >> 52) & 0x7FFu);
  const std::int64_t frac = static_cast<std::int64_t>(u & 0xFFFFFFFFFFFFFull);
  if (e == 0x7FF) {
    n.finite = false;
    return n;
  }
  n.mant = (e == 0) ? frac : (frac + fx::pow2(52));
  n.exp = (e == 0) ? -1074 : e - 1075;
  if (neg) n.mant = -n.mant;
  return n;
}

inline StoredNumber number_from_f32_bits(std::uint32_t u) {
  StoredNumber n;
  const bool neg = (u >> 31) != 0u;
  const std::int32_t e = static_cast<std::int32_t>((u >> 23) & 0xFFu);
  const std::int64_t frac = static_cast<std::int64_t>(u & 0x7FFFFFu);
  if (e == 0xFF) {
    n.finite = false;
    return n;
  }
  n.mant = (e == 0) ? frac : (frac + fx::pow2(23));
  n.exp = (e == 0) ? -149 : e - 150;
  if (neg) n.mant = -n.mant;
  return n;
}

inline StoredNumber number_from_fixed(std::int32_t raw, std::int32_t q) {
  StoredNumber n;
  n.mant = raw;
  n.exp = -q;
  return n;
}

/// Reads the scalar at p in the given stored kind (q: its Q for kFixed).
inline StoredNumber read_stored(const std::uint8_t* p, common::ScalarKind kind, std::int32_t q) {
  switch (kind) {
    case common::ScalarKind::kF64: return number_from_f64_bits(common::get_u64(p));
    case common::ScalarKind::kF32: return number_from_f32_bits(common::get_u32(p));
    case common::ScalarKind::kFixed: return number_from_fixed(common::get_i32(p), q);
  }
  StoredNumber bad;
  bad.finite = false;
  return bad;
}

/// Exact for f64 (|mant| < 2^53); float gets one correct rounding.
inline double number_to_double(const StoredNumber& n) { return std::ldexp(static_cast<double>(n.mant), n.exp); }

/// round(value * 2^q) into out; false when |result| > max_abs (or on overflow).
inline bool number_to_fixed_raw(const StoredNumber& n, std::int32_t q, std::int64_t max_abs, std::int64_t& out) {
  out = 0;
  if (!n.finite) return false;
  if (n.mant == 0) return true;
  const std::int32_t s = n.exp + q;
  const std::uint64_t mag = static_cast<std::uint64_t>(n.mant < 0 ? -n.mant : n.mant);
  std::int64_t v = 0;
  if (s >= 0) {
    if (fx::bit_length(mag) + s > 62) return false;
    v = n.mant * fx::pow2(s);
  } else if (s < -62) {
    v = 0;  // |mant| < 2^53: rounds to zero
  } else {
    v = fx::round_shift(n.mant, -s);
  }
  if (v > max_abs || v < -max_abs) return false;
  out = v;
  return true;
}

/// A positive multiplier in block floating point: value = m * 2^-shift with
/// m in [2^(bits-1), 2^bits). Keeps full relative precision for factors such
/// as inv_scale ~ 2e-3 or 1/f ~ 3e-4 that a plain Q format would starve.
struct ScaledMul {
  std::int32_t m = 0;
  std::int32_t shift = 0;
};

/// Both members in declaration order (the visitor protocol of
/// for_each_member in coefficient_table.hpp).
template <typename Visitor>
void for_each_member(const ScaledMul& s, Visitor&& v) {
  v(s.m);
  v(s.shift);
}

/// Normalises a positive integer ratio value = mant * 2^exp into ScaledMul.
inline bool scaled_from_parts(std::int64_t mant, std::int32_t exp, int bits, ScaledMul& out) {
  if (mant <= 0 || bits < 2 || bits > 31) return false;
  const int len = fx::bit_length(static_cast<std::uint64_t>(mant));
  std::int64_t m = 0;
  std::int32_t shift = 0;
  if (len > bits) {
    m = fx::round_shift(mant, len - bits);
    shift = static_cast<std::int32_t>(bits - len) - exp;
    if (m == fx::pow2(bits)) {
      m >>= 1;
      shift -= 1;
    }
  } else {
    m = mant * fx::pow2(bits - len);
    shift = static_cast<std::int32_t>(bits - len) - exp;
  }
  out.m = static_cast<std::int32_t>(m);
  out.shift = shift;
  return true;
}

inline bool number_to_scaled(const StoredNumber& n, int bits, ScaledMul& out) {
  if (!n.finite) return false;
  return scaled_from_parts(n.mant, n.exp, bits, out);
}

}  // namespace starcal::flight
