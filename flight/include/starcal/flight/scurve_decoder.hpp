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
//   kScurveMaxCorrectionPx                                                -> kOutOfRange
// Floating runtimes check in double from the stored numbers, the
// fixed-point runtime in integers (no floating point at load).
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/status.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_scurve_block.hpp"
#include "starcal/flight/scurve_corrector.hpp"
#include "starcal/flight/scurve_table.hpp"
#include "starcal/flight/stored_number.hpp"

namespace starcal::flight {

namespace detail {

using common::TableStatus;

/// The block's scalars, by S-curve index.
struct ScurveScalars {
  const std::uint8_t* payload;
  common::ScalarKind kind;
  std::size_t width;
  std::size_t bins;
  std::uint8_t q[4];
  StoredNumber operator()(std::size_t k) const {
    const std::uint8_t qk = q[static_cast<std::size_t>(common::scurve_q_class(k, bins))];
    return read_stored(payload + common::scb::kScalars + width * k, kind, qk);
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
  s.kind = static_cast<common::ScalarKind>(h.kind);
  s.width = h.geometry.width;
  s.bins = bins;
  if (b.length != common::scurve_payload_size(s.width, bins)) return TableStatus::kBadBlock;
  if (common::get_u16(p + scb::kReserved) != 0u) return TableStatus::kReservedNonZero;
  const bool is_fixed = s.kind == common::ScalarKind::kFixed;
  for (std::size_t c = 0; c < 4u; ++c) {
    s.q[c] = common::get_u8(p + common::scurve_q_offset(static_cast<common::ScurveQClass>(c)));
    if (is_fixed ? (s.q[c] > common::kMaxQ) : (s.q[c] != 0u)) return TableStatus::kReservedNonZero;
  }
  for (std::size_t k = 0; k < common::scurve_scalar_count(bins); ++k) {  // bounded by kScurveMaxBins
    if (!s(k).finite) return TableStatus::kNonFinite;
  }
  return TableStatus::kOk;
}

/// Largest rho2 over the detector's corners (double).
inline double scurve_max_rho2(double cx, double cy, double inv_r2, double w, double h) {
  const double xs[2] = {-0.5 - cx, w - 0.5 - cx};
  const double ys[2] = {-0.5 - cy, h - 0.5 - cy};
  double m = 0.0;
  for (double dx : xs) {
    for (double dy : ys) m = (dx * dx + dy * dy) * inv_r2 > m ? (dx * dx + dy * dy) * inv_r2 : m;
  }
  return m;
}

/// Floating runtimes: checks in double, then the line form per bin.
template <typename T, typename Table>
TableStatus scurve_decode_float(const ScurveScalars& s, Table& t) {
  namespace scb = common::scb;
  const double cx = number_to_double(s(scb::kCentreX)), cy = number_to_double(s(scb::kCentreY));
  const double ir2 = number_to_double(s(scb::kInvRadius2));
  const double W = t.info.detector_width, H = t.info.detector_height;
  if (!(cx >= -W / 4 && cx <= 1.25 * W && cy >= -H / 4 && cy <= 1.25 * H)) return TableStatus::kOutOfRange;
  if (!(ir2 >= common::kScurveMinInvRadius2)) return TableStatus::kOutOfRange;
  const double r2max = scurve_max_rho2(cx, cy, ir2, W, H);
  if (!(r2max <= common::kScurveMaxRho2)) return TableStatus::kOutOfRange;
  const std::size_t n = s.bins;
  for (std::size_t k = 0; k < 4u * n; k += 1u) {
    const double v = number_to_double(s(scb::kTables + k));
    const bool slope = (k / n) % 2u == 1u;
    const double other = number_to_double(s(scb::kTables + (slope ? k - n : k + n)));
    const double bound = slope ? std::fabs(other) + std::fabs(v) * r2max : std::fabs(v) + std::fabs(other) * r2max;
    if ((slope && !(std::fabs(v) <= common::kScurveMaxSlopePx)) || !(bound <= common::kScurveMaxCorrectionPx)) {
      return TableStatus::kOutOfRange;
    }
  }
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
  if (c.inv_radius2.shift < 19 || c.inv_radius2.shift > 64) return TableStatus::kOutOfRange;  // 2^-40 <= inv_radius2 <= 1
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

/// Fixed point: max rho2 (the runtime's own arithmetic) and the bound.
template <typename Table>
TableStatus scurve_check_fixed(Table& t) {
  using S = FixedScurveTable;
  auto& c = t.scurve;
  const std::int64_t xs[2] = {t.det_lo_x, t.det_hi_x}, ys[2] = {t.det_lo_y, t.det_hi_y};
  std::int64_t r2max = 0;
  for (std::int64_t x : xs) {
    for (std::int64_t y : ys) {
      const std::int64_t r = scurve_rho2_fixed(c, x, y);
      r2max = r > r2max ? r : r2max;
    }
  }
  if (r2max > 16 * fx::pow2(S::kQRho2)) return TableStatus::kOutOfRange;
  const std::int32_t* base[2] = {c.x_base, c.y_base};
  const std::int32_t* slope[2] = {c.x_slope, c.y_slope};
  for (std::size_t a = 0; a < 2u; ++a) {
    for (std::int32_t k = 0; k < c.bins; ++k) {
      const std::int64_t b = base[a][k] < 0 ? -static_cast<std::int64_t>(base[a][k]) : base[a][k];
      const std::int64_t sl = slope[a][k] < 0 ? -static_cast<std::int64_t>(slope[a][k]) : slope[a][k];
      if (b + fx::round_shift(sl * r2max, 20) > fx::pow2(S::kQBase)) return TableStatus::kOutOfRange;
    }
  }
  return TableStatus::kOk;
}

}  // namespace detail

/// Decodes the S-curve block b of a table whose body t holds (header h).
template <typename Table>
common::TableStatus decode_scurve_block(const std::uint8_t* bytes, const common::BlockRef& b,
                                        const common::TableHeader& h, Table& t) {
  using common::TableStatus;
  detail::ScurveScalars s{};
  TableStatus st = detail::scurve_structure(bytes, b, h, s);
  if (st != TableStatus::kOk) return st;
  if constexpr (Table::Repr::kFixed) {
    t.scurve.bins = 0;
    st = detail::scurve_convert_fixed(s, t);
    if (st != TableStatus::kOk) return st;
    t.scurve.bins = static_cast<std::int32_t>(s.bins);
    st = detail::scurve_check_fixed(t);
    if (st != TableStatus::kOk) t.scurve.bins = 0;
    return st;
  } else {
    return detail::scurve_decode_float<typename Table::RuntimeScalar>(s, t);
  }
}

}  // namespace starcal::flight
