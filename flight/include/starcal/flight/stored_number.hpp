// Exact decoding of one stored table scalar (f64, f32 or fixed with its Q)
// into value = mant * 2^exp, and its conversion to each runtime
// representation. Working from the integer bit pattern lets any stored kind
// load into any runtime scalar, and lets the fixed-point runtime load an f64
// table without a single floating-point instruction. Internal to the decoders
// (namespace detail): the stored forms are no part of the runtime's interface.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/flight/fixed.hpp"

namespace starcal::flight::detail {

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

/// A run of stored scalars of one kind, `width` bytes each, from `first`:
/// the one reader of a table's numbers (the body, the S-curve and thermal
/// blocks, the ground's report), which differ only in where their run
/// starts and which Q byte applies to which scalar.
struct StoredRun {
  const std::uint8_t* first = nullptr;
  common::ScalarKind kind{};
  std::size_t width = 0;
  /// Scalar k of the run (q: its Q for kFixed).
  StoredNumber at(std::size_t k, std::int32_t q) const { return read_stored(first + width * k, kind, q); }
};

/// The body's scalars of a table whose header h parsed kOk.
inline StoredRun body_run(const std::uint8_t* bytes, const common::TableHeader& h) {
  return StoredRun{bytes + h.geometry.scalars_offset, static_cast<common::ScalarKind>(h.kind), h.geometry.width};
}

/// Body scalar `index` (common::sc, then nodes and cells), with its class's Q.
inline StoredNumber body_number(const std::uint8_t* bytes, const common::TableHeader& h, std::size_t index) {
  return body_run(bytes, h).at(index, common::header_q(h, common::q_class_of(index, h.geometry.nodes)));
}

/// Whether the scalar at p in the given stored kind is finite: the exponent
/// field alone (read_stored(p, kind, q).finite, without decoding the rest).
inline bool stored_finite(const std::uint8_t* p, common::ScalarKind kind) {
  switch (kind) {
    case common::ScalarKind::kF64: return ((common::get_u32(p + 4) >> 20) & 0x7FFu) != 0x7FFu;
    case common::ScalarKind::kF32: return ((common::get_u32(p) >> 23) & 0xFFu) != 0xFFu;
    case common::ScalarKind::kFixed: return true;
  }
  return false;
}

/// mant · 2^exp as a double, exactly (|mant| < 2^53: every stored value is a
/// double), +0 for zero. A normal result is assembled from its bits with
/// integer operations (no floating-point instruction, no library call: the
/// load on a processor without an FPU); only a result outside the normal
/// range (a subnormal stored f64) goes through std::ldexp, which is exact there too.
inline double number_to_double(const StoredNumber& n) {
  if (n.mant == 0) return 0.0;
  const bool neg = n.mant < 0;
  const std::uint64_t mag = static_cast<std::uint64_t>(neg ? -n.mant : n.mant);
  // 53 (a normal stored f64) and 24 (a normal f32) without counting.
  const int len = (mag >> 52) == 1u ? 53 : ((mag >> 23) == 1u ? 24 : fx::bit_length(mag));  // 1..53
  const std::int64_t e = static_cast<std::int64_t>(n.exp) + len - 1;  // value = 1.f · 2^e
  if (len > 53 || e < -1022 || e > 1023) return std::ldexp(static_cast<double>(n.mant), n.exp);
  const std::uint64_t frac = (mag << (53 - len)) & 0xFFFFFFFFFFFFFull;  // the leading 1 is implicit
  const std::uint64_t bits = (neg ? (1ull << 63) : 0u) | (static_cast<std::uint64_t>(e + 1023) << 52) | frac;
  return common::f64_from_bits(bits);
}

/// |value| <= limit (0 <= limit < 2^62), compared exactly on the integers:
/// the decision of number_to_double(n) against ±limit (that double is exact),
/// without floating-point arithmetic.
inline bool number_within(const StoredNumber& n, std::int64_t limit) {
  if (n.mant == 0) return true;
  const std::uint64_t mag = static_cast<std::uint64_t>(n.mant < 0 ? -n.mant : n.mant);
  const std::uint64_t lim = static_cast<std::uint64_t>(limit);
  if (n.exp >= 0) return n.exp < 63 && mag <= (lim >> n.exp);  // mag·2^e <= L  <=>  mag <= floor(L / 2^e)
  // mag·2^-d <= L with q = floor(mag / 2^d), r the remainder: q < L, or q == L and r == 0.
  const std::int32_t d = -n.exp;
  if (d >= 53) return lim > 0u;  // 0 < value < 1 (mag < 2^53)
  const std::uint64_t q = mag >> d;
  return q < lim || (q == lim && (mag & ((std::uint64_t{1} << d) - 1u)) == 0u);
}

/// round(value * 2^q) into out; false when |result| > max_abs (or on overflow).
inline bool number_to_fixed_raw(const StoredNumber& n, std::int32_t q, std::int64_t max_abs, std::int64_t& out) {
  out = 0;
  if (!n.finite) return false;
  if (n.mant == 0) return true;
  const std::int32_t s = n.exp + q;
  const std::uint64_t mag = static_cast<std::uint64_t>(n.mant < 0 ? -n.mant : n.mant);
  std::int64_t v = 0;
  if (s >= 0) {
    // bit_length(mag) + s > 62, without counting the bits: mag >= 2^(62 - s).
    if (s > 62 || mag >= (std::uint64_t{1} << (62 - s))) return false;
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

/// number_to_fixed_raw(read_stored(p, kind, q_in), q, max_abs, out) for
/// one of the three stored kinds: the load's checks read some 2 000 numbers
/// of a 10 x 10 table this way, and without read_stored's case of an unknown
/// kind (which they cannot meet: the header was parsed) the compiler keeps
/// the number in registers (on the Cortex-M7 the plausibility checks went
/// from 210 800 to 181 800 instructions with this and StoredTable's
/// direct reads).
inline bool stored_to_fixed_raw(const std::uint8_t* p, common::ScalarKind kind, std::int32_t q_in, std::int32_t q,
                                std::int64_t max_abs, std::int64_t& out) {
  StoredNumber n;
  if (kind == common::ScalarKind::kF64) {
    n = number_from_f64_bits(common::get_u64(p));
  } else if (kind == common::ScalarKind::kF32) {
    n = number_from_f32_bits(common::get_u32(p));
  } else {
    n = number_from_fixed(common::get_i32(p), q_in);
  }
  return number_to_fixed_raw(n, q, max_abs, out);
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

}  // namespace starcal::flight::detail
