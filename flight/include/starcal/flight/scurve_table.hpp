// The pixel-phase (S-curve) correction in the runtime's own representation:
// one member of CoefficientTable (`scurve`), decoded from a table's S-curve
// block (common/table_scurve_block.hpp) by table_decoder.hpp and applied by
// scurve_corrector.hpp. bins == 0: the table has no S-curve block.
//
// Floating point (double, float): the model's periodic linear interpolation
// (common/scurve_model.hpp) rewritten at load, exactly in real arithmetic,
// as one straight line in the phase p per bin k, with the field dependence
// folded in:
//   c = (a0[k] + a1[k]·d2) + (b0[k] + b1[k]·d2)·p,    d2 = (x-cx)² + (y-cy)²
//   a0 = base[k] - k·Δbase,  a1 = (slope[k] - k·Δslope)·inv_radius2,
//   b0 = bins·Δbase,         b1 = bins·Δslope·inv_radius2,
//   Δ = value[(k+1) mod bins] - value[k],
// so that a star costs one floor, one conversion and four multiply-adds per
// axis. Entry k = bins repeats bin bins-1: a phase that rounds up to 1.0
// (a centroid just below an integer) lands there and gets T[0], as the
// model's clamp gives.
//
// Fixed point (FixedPx): the model's form itself, in integers (range
// analysis in scurve_corrector.hpp): base Q30, slope Q24, centre Q16,
// inv_radius2 as m·2^-shift with a 25-bit m; entry bins repeats entry 0, so
// that the interpolation needs no modulo.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "starcal/common/crc32.hpp"
#include "starcal/common/scurve_model.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/stored_number.hpp"

namespace starcal::flight {

inline constexpr std::size_t kScurveEntries = common::kScurveMaxBins + 1u;

template <typename T>
struct ScurveTable {
  std::int32_t bins = 0;  ///< 0: no S-curve
  T bins_t{};             ///< bins as T
  T centre_x{}, centre_y{};
  T xa0[kScurveEntries]{}, xa1[kScurveEntries]{}, xb0[kScurveEntries]{}, xb1[kScurveEntries]{};
  T ya0[kScurveEntries]{}, ya1[kScurveEntries]{}, yb0[kScurveEntries]{}, yb1[kScurveEntries]{};
};

struct FixedScurveTable {
  static constexpr std::int32_t kQBase = 30;
  static constexpr std::int32_t kQSlope = 24;
  static constexpr std::int32_t kQRho2 = 26;
  static constexpr int kMulBitsInvRadius2 = 25;
  std::int32_t bins = 0;  ///< 0: no S-curve
  std::int32_t centre_x = 0, centre_y = 0;  ///< Q16
  ScaledMul inv_radius2{};
  std::int32_t x_base[kScurveEntries]{}, x_slope[kScurveEntries]{};
  std::int32_t y_base[kScurveEntries]{}, y_slope[kScurveEntries]{};
};

template <typename Scalar>
struct ScurveRepr {
  using Type = ScurveTable<Scalar>;
};
template <>
struct ScurveRepr<FixedPx> {
  using Type = FixedScurveTable;
};

namespace detail {
template <typename T>
std::uint32_t scurve_feed(std::uint32_t state, const T* p, std::size_t count) {
  static_assert(std::is_trivially_copyable<T>::value, "object bytes must be defined");
  return common::crc32_update(state, reinterpret_cast<const std::uint8_t*>(p), sizeof(T) * count);
}
}  // namespace detail

/// CRC-32 state fed with the used content of an S-curve (for the scrub).
template <typename T>
std::uint32_t scurve_crc_update(std::uint32_t s, const ScurveTable<T>& c) {
  using detail::scurve_feed;
  const std::size_t n = (c.bins > 0 && static_cast<std::size_t>(c.bins) < kScurveEntries)
                            ? static_cast<std::size_t>(c.bins) + 1u : 0u;
  s = scurve_feed(s, &c.bins, 1);
  s = scurve_feed(s, &c.bins_t, 1);
  s = scurve_feed(s, &c.centre_x, 1);
  s = scurve_feed(s, &c.centre_y, 1);
  const T* arrays[8] = {c.xa0, c.xa1, c.xb0, c.xb1, c.ya0, c.ya1, c.yb0, c.yb1};
  for (const T* a : arrays) s = scurve_feed(s, a, n);
  return s;
}

inline std::uint32_t scurve_crc_update(std::uint32_t s, const FixedScurveTable& c) {
  using detail::scurve_feed;
  const std::size_t n = (c.bins > 0 && static_cast<std::size_t>(c.bins) < kScurveEntries)
                            ? static_cast<std::size_t>(c.bins) + 1u : 0u;
  const std::int32_t head[5] = {c.bins, c.centre_x, c.centre_y, c.inv_radius2.m, c.inv_radius2.shift};
  s = scurve_feed(s, head, 5);
  const std::int32_t* arrays[4] = {c.x_base, c.x_slope, c.y_base, c.y_slope};
  for (const std::int32_t* a : arrays) s = scurve_feed(s, a, n);
  return s;
}

}  // namespace starcal::flight
