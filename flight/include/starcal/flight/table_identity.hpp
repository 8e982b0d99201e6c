// What table a store is correcting with, for housekeeping telemetry: the
// packed table's CRC-32 (the NAME_CRC32 of `starcal export-c`, the crc32 of
// `inspect` and of the fit report), its format version, mesh, scalar kind,
// the blocks it carries, and (filled by TableStore::identity) the slot it
// occupies and how many activations the store has made. Integers only, so
// that the fixed-point runtime reports it without floating point.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "starcal/common/thermal_model.hpp"
#include "starcal/flight/coefficient_table.hpp"

namespace starcal::flight {

/// Field for field the C interface's starcal_table_info (starcal.h).
struct TableIdentity {
  std::uint32_t crc32 = 0;        ///< CRC-32 of the packed table
  std::uint32_t total_bytes = 0;  ///< size of the packed table
  /// Temperature model (thermal_order != 0): the calibrated range and the
  /// reference temperature, °C in Q16 (0 without a model). The optics are
  /// extrapolated up to common::kThermalMarginC beyond the range.
  std::int32_t thermal_lo_q16 = 0, thermal_hi_q16 = 0, thermal_reference_q16 = 0;
  std::uint16_t format_version = 0;
  std::uint16_t nx = 0, ny = 0;  ///< mesh nodes per axis
  std::uint16_t detector_width = 0, detector_height = 0;
  std::uint16_t scurve_bins = 0;    ///< 0: no S-curve block
  std::uint16_t activations = 0;    ///< activations of the store since it was built, modulo 65536
  std::uint8_t scalar_kind = 0;     ///< common::ScalarKind: 1 f64, 2 f32, 3 fixed
  std::uint8_t slot = 0;            ///< the store slot holding the table (0 or 1)
  std::uint8_t thermal_order = 0;   ///< 0: no temperature model; else its order (1 or 2)
  /// 1: every star's cell is found by the exact lookup (TableInfo::exact_lookup)
  std::uint8_t exact_lookup = 0;
  /// The S-curve's largest phase slope s, px per px in Q8 (rounded up; 0
  /// without an S-curve): float's rounding of a centroid before the
  /// correction costs at most (1 + s) times that rounding (docs/table-format.md).
  std::uint16_t scurve_phase_slope_q8 = 0;
};

namespace detail {

/// °C in Q16 from a decoded temperature (the decoder made the floating
/// value from Q16, so this is exact; clamped so that no value is out of
/// the integer's range).
template <typename T>
inline std::int32_t celsius_q16(T c) {
  T s = c * T(65536);
  s = s > T(2.0e9) ? T(2.0e9) : (s < T(-2.0e9) ? T(-2.0e9) : s);
  return static_cast<std::int32_t>(s < T(0) ? s - T(0.5) : s + T(0.5));
}
inline std::int32_t celsius_q16(std::int32_t q16) { return q16; }

/// The identity of a decoded table (slot and activations left 0).
template <typename Scalar, std::size_t NX, std::size_t NY>
inline TableIdentity identity_of(const CoefficientTable<Scalar, NX, NY>& t) {
  TableIdentity id;
  id.crc32 = t.info.stored_crc;
  id.total_bytes = t.info.total_size;
  id.format_version = t.info.format_version;
  id.nx = static_cast<std::uint16_t>(t.info.nx);
  id.ny = static_cast<std::uint16_t>(t.info.ny);
  id.detector_width = t.info.detector_width;
  id.detector_height = t.info.detector_height;
  id.scalar_kind = static_cast<std::uint8_t>(t.info.stored_kind);
  id.scurve_bins = static_cast<std::uint16_t>(t.scurve.bins);
  id.scurve_phase_slope_q8 = t.info.scurve_phase_slope_q8;
  id.exact_lookup = t.info.exact_lookup;
  const auto& m = t.thermal;
  if (m.order != 0) {
    constexpr std::int32_t kMarginQ16 = static_cast<std::int32_t>(common::kThermalMarginC * 65536.0);
    id.thermal_order = static_cast<std::uint8_t>(m.order);
    id.thermal_lo_q16 = detail::celsius_q16(m.lo) + kMarginQ16;  // the decoder widened the range by the margin
    id.thermal_hi_q16 = detail::celsius_q16(m.hi) - kMarginQ16;
    id.thermal_reference_q16 = detail::celsius_q16(m.reference);
  }
  return id;
}

}  // namespace detail

}  // namespace starcal::flight
