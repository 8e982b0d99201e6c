// Little-endian byte order, decoded byte by byte with shifts, so that the same
// packed table reads identically on little- and big-endian processors (the
// table has one fixed byte order, readable on big-endian processors). Never memcpy a
// struct; the only memcpy here moves one scalar's bits between an integer and
// the floating type of the same width (the C++17 way to bit-cast).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace starcal::common {

inline void put_u8(std::uint8_t* p, std::uint8_t v) { p[0] = v; }

inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFFu);
  p[1] = static_cast<std::uint8_t>((v >> 8) & 0xFFu);
}

inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (std::size_t k = 0; k < 4u; ++k) p[k] = static_cast<std::uint8_t>((v >> (8u * k)) & 0xFFu);
}

inline void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (std::size_t k = 0; k < 8u; ++k) p[k] = static_cast<std::uint8_t>((v >> (8u * k)) & 0xFFu);
}

inline std::uint8_t get_u8(const std::uint8_t* p) { return p[0]; }

inline std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(static_cast<std::uint16_t>(p[0]) |
                                    static_cast<std::uint16_t>(static_cast<std::uint16_t>(p[1]) << 8));
}

// Written out byte by byte (not as a loop): compilers recognise the pattern
// and emit one word load where the processor allows unaligned loads (x86,
// Cortex-M3/M7), and the loop form they do not.
inline std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

inline std::uint64_t get_u64(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(get_u32(p)) | (static_cast<std::uint64_t>(get_u32(p + 4)) << 32);
}

/// Two's complement reinterpretation without implementation-defined casts.
inline std::int32_t u32_to_i32(std::uint32_t u) {
  return (u <= 0x7FFFFFFFu) ? static_cast<std::int32_t>(u)
                            : static_cast<std::int32_t>(static_cast<std::int64_t>(u) - 4294967296LL);
}
inline std::uint32_t i32_to_u32(std::int32_t v) { return static_cast<std::uint32_t>(v); }

inline void put_i32(std::uint8_t* p, std::int32_t v) { put_u32(p, i32_to_u32(v)); }
inline std::int32_t get_i32(const std::uint8_t* p) { return u32_to_i32(get_u32(p)); }

// IEEE 754 binary32 / binary64 bit patterns. Only meaningful on targets whose
// float/double are IEEE 754 (all starcal targets; soft-float included).
static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE 754 float/double expected");

inline std::uint32_t f32_bits(float v) {
  std::uint32_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  return u;
}
inline float f32_from_bits(std::uint32_t u) {
  float v = 0.0f;
  std::memcpy(&v, &u, sizeof v);
  return v;
}
inline std::uint64_t f64_bits(double v) {
  std::uint64_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  return u;
}
inline double f64_from_bits(std::uint64_t u) {
  double v = 0.0;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

inline void put_f32(std::uint8_t* p, float v) { put_u32(p, f32_bits(v)); }
inline void put_f64(std::uint8_t* p, double v) { put_u64(p, f64_bits(v)); }
inline double get_f64(const std::uint8_t* p) { return f64_from_bits(get_u64(p)); }

}  // namespace starcal::common
