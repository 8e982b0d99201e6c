// The load premises: what a table must satisfy for the fixed-point range
// analysis (corrector.hpp) to hold, in integers, in one place. The main
// decoder (table_decoder.hpp), the S-curve decoder (scurve_decoder.hpp), the
// temperature decoder (thermal_decoder.hpp, at every usable temperature) and
// the plausibility checks (table_plausibility.hpp) all read their limits from
// here, so that a premise changed here changes in every check at once.
//
// A bound proportional to a detector dimension is a DimFraction, dim·numer/
// denom px, evaluated in the Q format the check works in (exact whenever
// denom divides 2^q, which the static_asserts below make sure of for the
// formats in use).
#pragma once

#include <cstdint>

#include "starcal/flight/fixed.hpp"

namespace starcal::flight::detail {

/// dim·numer/denom pixels.
struct DimFraction {
  std::int64_t numer;
  std::int64_t denom;
  /// The bound for a dimension of dim px, in Q(q) (dim·2^q·numer/denom).
  constexpr std::int64_t in_q(std::int64_t dim, int q) const { return dim * fx::pow2(q) * numer / denom; }
};

namespace premise {

/// The clamp box [-W/4, 1.25W] x [-H/4, 1.25H]: the polynomial's centre, the
/// principal point (x0, y0) and the S-curve's centre lie in it; the
/// fixed-point corrector clamps every input into it.
inline constexpr DimFraction kBoxLo{-1, 4};
inline constexpr DimFraction kBoxHi{5, 4};
/// Every mesh node in [-W/2, 1.5W] x [-H/2, 1.5H].
inline constexpr DimFraction kNodeLo{-1, 2};
inline constexpr DimFraction kNodeHi{3, 2};
/// The focal length: f >= 1.5·max(W, H) (the field of view is at most about
/// 37°, so |x' - x0| / f <= 1 on the box) and f <= kFocalMaxPx (a stored
/// pixel value: below 2^15, so that f fits Q16 in 32 bits).
inline constexpr DimFraction kFocalMin{3, 2};
inline constexpr std::int64_t kFocalMaxPx = 32767;
/// |rx[k]|, |ry[k]| <= this many px (the polynomial's Q49 sum stays below 2^62).
inline constexpr std::int64_t kPolyCoefMaxPx = 256;
/// The total correction bound B of table_plausibility.hpp, on each axis:
/// B <= max(W, H) / kCorrectionLensDivisor (an eighth of the image is far
/// beyond a star tracker's optics) and B <= min(W, H) / kCorrectionBoxDivisor
/// (the corrected point of a star on the detector stays inside the box).
inline constexpr std::int64_t kCorrectionLensDivisor = 8;
inline constexpr std::int64_t kCorrectionBoxDivisor = 4;

// Every fraction exact in the Q formats the checks use (Q16 positions, Q24
// temperature bounds): denom divides 2^16. The box must reach 1/4 beyond the
// detector on each side, the correction bound keeps the corrected point in it.
static_assert(fx::pow2(16) % kBoxLo.denom == 0 && fx::pow2(16) % kBoxHi.denom == 0, "box exact in Q16");
static_assert(fx::pow2(16) % kNodeLo.denom == 0 && fx::pow2(16) % kNodeHi.denom == 0, "node range exact in Q16");
static_assert(fx::pow2(16) % kFocalMin.denom == 0 && (2 * kFocalMin.numer) % kFocalMin.denom == 0,
              "f's lower bound exact in Q16 and as twice its value (stored_within)");
static_assert(-kBoxLo.numer * kCorrectionBoxDivisor == kBoxLo.denom &&
                  (kBoxHi.numer - kBoxHi.denom) * kCorrectionBoxDivisor == kBoxHi.denom,
              "a correction of at most min(W, H)/4 keeps a star on the detector inside the box");

}  // namespace premise

}  // namespace starcal::flight::detail
