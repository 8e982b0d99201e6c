// Decoding and validating a table's S-curve block
// (common/table_scurve_block.hpp) into CoefficientTable::scurve. Called by
// decode_table (table_decoder.hpp) once the body has been decoded and the
// detector bounds derived. Checks, in order:
//   payload shorter than its fixed part, bins outside
//   kScurveMinBins..kScurveMaxBins, payload length != 8 + w·(3 + 4·bins) -> kBadBlock
//   reserved bytes != 0, Q bytes != 0 (f64/f32) or > kMaxQ (fixed)       -> kReservedNonZero
//   any scalar NaN or infinite                                            -> kNonFinite
//   centre outside the clamp box, inv_radius2 < kScurveMinInvRadius2,
//   max rho2 over the detector corners > kScurveMaxRho2,
//   |slope| > kScurveMaxSlopePx, |base| + |slope|·max rho2 >
//   kScurveMaxCorrectionPx, a phase slope bins·max(|Δbase|, |Δbase +
//   Δslope·max rho2|) to the next bin > kScurveMaxPhaseSlope              -> kOutOfRange
// The largest phase slope of a block that loads is kept in
// TableInfo::scurve_phase_slope_q8 (the same integer in every runtime).
// Every runtime decides in integers on the stored numbers (scurve_decide,
// the fixed-point runtime's forms), so that all accept the same blocks; the
// fixed-point runtime has no floating point at load.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/status.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_scurve_block.hpp"
#include "starcal/flight/load_premises.hpp"
#include "starcal/flight/scurve_corrector.hpp"
#include "starcal/flight/scurve_table.hpp"
#include "starcal/flight/stored_number.hpp"

namespace starcal::flight {

namespace detail {

using common::TableStatus;

/// The block's scalars, by S-curve index.
struct ScurveScalars {
  const std::uint8_t* payload;
  StoredRun run;  ///< from the payload's first scalar
  std::size_t bins;
  std::uint8_t q[4];
  StoredNumber operator()(std::size_t k) const {
    return run.at(k, q[static_cast<std::size_t>(common::scurve_q_class(k, bins))]);
  }
};

/// Sizes, reserved bytes, Q bytes and finiteness of the block's scalars.
inline TableStatus scurve_structure(const std::uint8_t* bytes, const common::BlockRef& b,
                                    const common::TableHeader& h, ScurveScalars& s) {
  namespace scb = common::scb;
  if (b.length < scb::kScalars) return TableStatus::kBadBlock;
  const std::uint8_t* p = bytes + b.payload_offset;
  const std::uint16_t bins = common::get_u16(p + scb::kBins);
  if (bins < common::kScurveMinBins || bins > common::kScurveMaxBins) return TableStatus::kBadBlock;
  s.payload = p;
  s.run = StoredRun{p + scb::kScalars, static_cast<common::ScalarKind>(h.kind), h.geometry.width};
  s.bins = bins;
  if (b.length != common::scurve_payload_size(s.run.width, bins)) return TableStatus::kBadBlock;
  if (common::get_u16(p + scb::kReserved) != 0u) return TableStatus::kReservedNonZero;
  const bool is_fixed = s.run.kind == common::ScalarKind::kFixed;
  for (std::size_t c = 0; c < 4u; ++c) {
    s.q[c] = common::get_u8(p + common::scurve_q_offset(static_cast<common::ScurveQClass>(c)));
    if (is_fixed ? (s.q[c] > common::kMaxQ) : (s.q[c] != 0u)) return TableStatus::kReservedNonZero;
  }
  for (std::size_t k = 0; k < common::scurve_scalar_count(bins); ++k) {  // bounded by kScurveMaxBins
    if (!s(k).finite) return TableStatus::kNonFinite;
  }
  return TableStatus::kOk;
}

/// One value of the block in the fixed-point runtime's form: round(v·2^q),
/// false beyond ±lim.
inline bool scurve_raw(const ScurveScalars& s, std::size_t k, std::int32_t q, std::int64_t lim, std::int64_t& v) {
  return number_to_fixed_raw(s(k), q, lim, v);
}

/// The phase slope of one bin in Q30 px/px: bins·max(|Δb|, |Δb + Δs·r2max|)
/// from the raw values v = {base k, slope k, base k+1, slope k+1} (Q30, Q24,
/// Q30, Q24) and r2max (Q26). |Δs|·r2max < 2^31·2^30: no overflow.
inline std::int64_t scurve_bin_phase_slope(std::int64_t bins, const std::int64_t v[4], std::int64_t r2max) {
  const std::int64_t db = v[2] - v[0];
  const std::int64_t far = db + fx::round_shift((v[3] - v[1]) * r2max, 20);
  const std::int64_t a = db < 0 ? -db : db, b = far < 0 ? -far : far;
  return bins * (a > b ? a : b);
}

/// Every bin and axis: |base| <= 1 px and |slope| <= kScurveMaxSlopePx in
/// their Q forms, |base| + |slope|·r2max <= kScurveMaxCorrectionPx, and the
/// phase slope to the next bin (cyclic) <= kScurveMaxPhaseSlope.
/// r2max: the largest rho2 over the detector, Q26. phase_slope: the
/// largest phase slope, Q30 px/px.
inline TableStatus scurve_decide_tables(const ScurveScalars& s, std::int64_t r2max, std::int64_t& phase_slope) {
  namespace scb = common::scb;
  using S = FixedScurveTable;
  static_assert(common::kScurveMaxCorrectionPx == 1.0, "1 px in Q30");
  static_assert(common::kScurveMaxSlopePx == 64.0, "slope limit in Q24");
  static_assert(common::kScurveMaxPhaseSlope == 16.0, "phase slope limit in Q30");
  constexpr std::int64_t kOnePx = fx::pow2(S::kQBase);
  const std::size_t n = s.bins;
  const std::int64_t lim[2] = {kOnePx, 64 * fx::pow2(S::kQSlope)};
  phase_slope = 0;
  for (std::size_t axis = 0; axis < 2u; ++axis) {
    const std::size_t base0 = scb::kTables + 2u * n * axis;
    for (std::size_t k = 0; k < n; ++k) {  // bounded by kScurveMaxBins
      const std::size_t k1 = (k + 1u) % n;
      std::int64_t v[4] = {};  // base k, slope k, base k1, slope k1
      const std::size_t at[4] = {base0 + k, base0 + n + k, base0 + k1, base0 + n + k1};
      for (std::size_t e = 0; e < 4u; ++e) {
        if (!scurve_raw(s, at[e], e % 2u == 0u ? S::kQBase : S::kQSlope, lim[e % 2u], v[e])) {
          return TableStatus::kOutOfRange;
        }
      }
      const std::int64_t b = v[0] < 0 ? -v[0] : v[0], sl = v[1] < 0 ? -v[1] : v[1];
      if (b + fx::round_shift(sl * r2max, 20) > kOnePx) return TableStatus::kOutOfRange;
      const std::int64_t p = scurve_bin_phase_slope(static_cast<std::int64_t>(n), v, r2max);
      if (p > 16 * kOnePx) return TableStatus::kOutOfRange;
      phase_slope = p > phase_slope ? p : phase_slope;
    }
  }
  return TableStatus::kOk;
}

/// Q30 px/px to TableInfo::scurve_phase_slope_q8 (Q8, rounded up: the bound
/// a flight engineer reads is never below the table's).
inline std::uint16_t scurve_phase_slope_q8(std::int64_t q30) {
  return static_cast<std::uint16_t>((q30 + fx::pow2(22) - 1) >> 22);  // <= 16·2^8
}

/// The block's range decision for every runtime, in integers on the stored
/// numbers (the forms of FixedScurveTable: centre Q16, inv_radius2 a 25-bit
/// mantissa, rho2 Q26, base Q30, slope Q24), so that double, float and
/// FixedPx accept exactly the same blocks. W, H: the detector in px.
/// phase_slope: the block's largest phase slope, Q30 px/px (when kOk).
inline TableStatus scurve_decide(const ScurveScalars& s, std::int64_t W, std::int64_t H, std::int64_t& phase_slope) {
  namespace scb = common::scb;
  using S = FixedScurveTable;
  constexpr std::int64_t kOne = fx::pow2(16);
  std::int64_t cx = 0, cy = 0;
  if (!scurve_raw(s, scb::kCentreX, 16, fx::kI32Max, cx) || !scurve_raw(s, scb::kCentreY, 16, fx::kI32Max, cy)) {
    return TableStatus::kOutOfRange;
  }
  // The clamp box [-W/4, 1.25W] x [-H/4, 1.25H] in Q16, as derive_bounds.
  using premise::kBoxHi;
  using premise::kBoxLo;
  if (!(cx >= kBoxLo.in_q(W, 16) && cx <= kBoxHi.in_q(W, 16) && cy >= kBoxLo.in_q(H, 16) && cy <= kBoxHi.in_q(H, 16))) {
    return TableStatus::kOutOfRange;
  }
  ScaledMul ir2{};
  if (!number_to_scaled(s(scb::kInvRadius2), S::kMulBitsInvRadius2, ir2)) return TableStatus::kOutOfRange;
  if (ir2.shift < S::kMinShiftInvRadius2 || ir2.shift > S::kMaxShiftInvRadius2) {
    return TableStatus::kOutOfRange;  // 2^-40 <= inv_radius2 <= 1
  }
  const std::int64_t xs[2] = {-kOne / 2, W * kOne - kOne / 2}, ys[2] = {-kOne / 2, H * kOne - kOne / 2};
  std::int64_t r2max = 0;
  for (std::int64_t x : xs) {
    for (std::int64_t y : ys) {
      const std::int64_t r = scurve_rho2_q26(cx, cy, ir2, x, y);
      r2max = r > r2max ? r : r2max;
    }
  }
  if (r2max > 16 * fx::pow2(S::kQRho2)) return TableStatus::kOutOfRange;
  return scurve_decide_tables(s, r2max, phase_slope);
}

/// Floating runtimes: the integer decision, then the line form per bin.
template <typename T, typename Table>
TableStatus scurve_decode_float(const ScurveScalars& s, Table& t) {
  namespace scb = common::scb;
  std::int64_t phase_slope = 0;
  const TableStatus st = scurve_decide(s, t.info.detector_width, t.info.detector_height, phase_slope);
  if (st != TableStatus::kOk) return st;
  t.info.scurve_phase_slope_q8 = scurve_phase_slope_q8(phase_slope);
  const double cx = number_to_double(s(scb::kCentreX)), cy = number_to_double(s(scb::kCentreY));
  const double ir2 = number_to_double(s(scb::kInvRadius2));
  const std::size_t n = s.bins;
  auto& c = t.scurve;
  T* out[8] = {c.xa0, c.xa1, c.xb0, c.xb1, c.ya0, c.ya1, c.yb0, c.yb1};
  for (std::size_t axis = 0; axis < 2u; ++axis) {
    const std::size_t base0 = scb::kTables + 2u * n * axis, slope0 = base0 + n;
    for (std::size_t k = 0; k <= n; ++k) {
      const std::size_t m = k < n ? k : n - 1u, m1 = (m + 1u) % n;
      const double b = number_to_double(s(base0 + m)), sl = number_to_double(s(slope0 + m));
      const double db = number_to_double(s(base0 + m1)) - b, ds = number_to_double(s(slope0 + m1)) - sl;
      const double km = static_cast<double>(m), bn = static_cast<double>(n);
      out[4u * axis + 0u][k] = static_cast<T>(b - km * db);
      out[4u * axis + 1u][k] = static_cast<T>((sl - km * ds) * ir2);
      out[4u * axis + 2u][k] = static_cast<T>(bn * db);
      out[4u * axis + 3u][k] = static_cast<T>(bn * ds * ir2);
    }
  }
  c.centre_x = static_cast<T>(cx);
  c.centre_y = static_cast<T>(cy);
  c.bins_t = static_cast<T>(n);
  c.bins = static_cast<std::int32_t>(n);
  return TableStatus::kOk;
}

/// The fixed-point runtime's conversions (integers only).
template <typename Table>
TableStatus scurve_convert_fixed(const ScurveScalars& s, Table& t) {
  namespace scb = common::scb;
  using S = FixedScurveTable;
  auto& c = t.scurve;
  std::int64_t v = 0;
  if (!number_to_fixed_raw(s(scb::kCentreX), 16, fx::kI32Max, v)) return TableStatus::kOutOfRange;
  c.centre_x = static_cast<std::int32_t>(v);
  if (!number_to_fixed_raw(s(scb::kCentreY), 16, fx::kI32Max, v)) return TableStatus::kOutOfRange;
  c.centre_y = static_cast<std::int32_t>(v);
  if (!(c.centre_x >= t.box_lo_x && c.centre_x <= t.box_hi_x && c.centre_y >= t.box_lo_y &&
        c.centre_y <= t.box_hi_y)) {
    return TableStatus::kOutOfRange;
  }
  if (!number_to_scaled(s(scb::kInvRadius2), S::kMulBitsInvRadius2, c.inv_radius2)) return TableStatus::kOutOfRange;
  if (c.inv_radius2.shift < S::kMinShiftInvRadius2 || c.inv_radius2.shift > S::kMaxShiftInvRadius2) {
    return TableStatus::kOutOfRange;  // 2^-40 <= inv_radius2 <= 1
  }
  const std::size_t n = s.bins;
  std::int32_t* out[4] = {c.x_base, c.x_slope, c.y_base, c.y_slope};
  for (std::size_t k = 0; k < 4u * n; ++k) {
    const bool slope = (k / n) % 2u == 1u;
    const std::int32_t q = slope ? S::kQSlope : S::kQBase;
    const std::int64_t lim = slope ? 64 * fx::pow2(S::kQSlope) : fx::pow2(S::kQBase);
    if (!number_to_fixed_raw(s(scb::kTables + k), q, lim, v)) return TableStatus::kOutOfRange;
    out[k / n][k % n] = static_cast<std::int32_t>(v);
  }
  for (std::size_t a = 0; a < 4u; ++a) out[a][n] = out[a][0];  // the repeated entry
  return TableStatus::kOk;
}

/// Decodes the S-curve block b of a table whose body t holds (header h).
template <typename Table>
common::TableStatus decode_scurve_block(const std::uint8_t* bytes, const common::BlockRef& b,
                                        const common::TableHeader& h, Table& t) {
  using common::TableStatus;
  ScurveScalars s{};
  TableStatus st = scurve_structure(bytes, b, h, s);
  if (st != TableStatus::kOk) return st;
  if constexpr (Table::Repr::kFixed) {
    t.scurve.bins = 0;
    std::int64_t phase_slope = 0;
    st = scurve_decide(s, t.info.detector_width, t.info.detector_height, phase_slope);
    if (st != TableStatus::kOk) return st;
    t.info.scurve_phase_slope_q8 = scurve_phase_slope_q8(phase_slope);
    st = scurve_convert_fixed(s, t);
    if (st != TableStatus::kOk) return st;
    t.scurve.bins = static_cast<std::int32_t>(s.bins);
    return st;
  } else {
    return scurve_decode_float<typename Table::RuntimeScalar>(s, t);
  }
}

}  // namespace detail

}  // namespace starcal::flight
