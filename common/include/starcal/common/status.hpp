// Status codes shared by the flight runtime and the ground tools (loading
// returns a status, never asserts; `apply` writes the per-star status column).
#pragma once

#include <cstdint>

namespace starcal::common {

/// Result of decoding / validating / activating / scrubbing a packed table.
/// The numeric values are part of the interface (telemetry); never renumber.
enum class TableStatus : std::uint8_t {
  kOk = 0,
  kTooShort = 1,            ///< buffer shorter than the header, or than the size the header declares
  kBadMagic = 2,            ///< not a starcal table
  kBadVersion = 3,          ///< format version this runtime does not read
  kBadScalarKind = 4,       ///< unknown scalar kind, or width byte disagrees with the kind
  kSizeMismatch = 5,        ///< declared total size differs from the size the dimensions imply
  kBadCrc = 6,              ///< CRC-32 mismatch (corrupted in transit or, for verify(), in RAM)
  kDimensionOutOfRange = 7, ///< mesh or detector dimensions outside what the format allows
  kExceedsCapacity = 8,     ///< mesh larger than this runtime's compile-time capacity
  kNonFinite = 9,           ///< a stored floating value is NaN or infinite
  kOutOfRange = 10,         ///< a value outside its documented range (or unrepresentable in fixed point)
  kBadMesh = 11,            ///< folded / non-convex / wrongly ordered cell
  kLookupUnbounded = 12,    ///< the affine index guess is too poor for the bounded cell walk
  kReservedNonZero = 13,    ///< a reserved field or Q byte is not what the kind requires
  kNoActiveTable = 14,      ///< activate/verify/correct with no (valid) table
  kSlotBusy = 15,           ///< a reader still uses the slot a new load would overwrite; retry later
  kNothingToActivate = 16,  ///< activate() without a validated pending load
  kBadBlock = 17,           ///< an optional block overruns, repeats, is missing, or its payload has the wrong size
  kUnknownBlock = 18,       ///< a block this runtime does not know is marked "must understand"
  kBadAlignment = 19,       ///< caller-provided storage not aligned for what is built in it (C interface)
};

/// How many TableStatus values there are (0 .. kTableStatusCount - 1): the C
/// interface checks its enumeration against it, and the static_assert after
/// table_status_name() ties it to the names.
inline constexpr std::uint8_t kTableStatusCount = 20u;

/// Human-readable name of a TableStatus (static storage, never null).
constexpr const char* table_status_name(TableStatus s) {
  switch (s) {
    case TableStatus::kOk: return "ok";
    case TableStatus::kTooShort: return "too_short";
    case TableStatus::kBadMagic: return "bad_magic";
    case TableStatus::kBadVersion: return "bad_version";
    case TableStatus::kBadScalarKind: return "bad_scalar_kind";
    case TableStatus::kSizeMismatch: return "size_mismatch";
    case TableStatus::kBadCrc: return "bad_crc";
    case TableStatus::kDimensionOutOfRange: return "dimension_out_of_range";
    case TableStatus::kExceedsCapacity: return "exceeds_capacity";
    case TableStatus::kNonFinite: return "non_finite";
    case TableStatus::kOutOfRange: return "out_of_range";
    case TableStatus::kBadMesh: return "bad_mesh";
    case TableStatus::kLookupUnbounded: return "lookup_unbounded";
    case TableStatus::kReservedNonZero: return "reserved_nonzero";
    case TableStatus::kNoActiveTable: return "no_active_table";
    case TableStatus::kSlotBusy: return "slot_busy";
    case TableStatus::kNothingToActivate: return "nothing_to_activate";
    case TableStatus::kBadBlock: return "bad_block";
    case TableStatus::kUnknownBlock: return "unknown_block";
    case TableStatus::kBadAlignment: return "bad_alignment";
  }
  return "unknown";
}

namespace detail {
/// Every value below kTableStatusCount has a name, the next one has none (a
/// new enumerator without a name fails -Wswitch, one beyond the count fails here).
constexpr bool table_status_count_is_exact() {
  for (unsigned v = 0; v < kTableStatusCount; ++v) {
    const char* n = table_status_name(static_cast<TableStatus>(v));
    if (n[0] == 'u' && n[1] == 'n' && n[2] == 'k' && n[3] == 'n' && n[4] == 'o' && n[5] == 'w' && n[6] == 'n' &&
        n[7] == '\0') {
      return false;
    }
  }
  return table_status_name(static_cast<TableStatus>(kTableStatusCount))[0] == 'u';
}
}  // namespace detail
static_assert(detail::table_status_count_is_exact(), "kTableStatusCount must be the number of TableStatus values");

/// Per-star status: bit flags, several may hold at once (the `status` column
/// of `apply`). 0 = ok.
using StarStatus = std::uint8_t;
inline constexpr StarStatus kStarOk = 0u;
inline constexpr StarStatus kStarExtrapolated = 1u;  ///< outside the node mesh: border cell by clamped index
inline constexpr StarStatus kStarFlaggedCell = 2u;   ///< the cell has a synthesised corner or is disabled
inline constexpr StarStatus kStarOffDetector = 4u;   ///< centroid outside [-0.5, W-0.5) x [-0.5, H-0.5)
inline constexpr StarStatus kStarNonFinite = 8u;     ///< NaN/inf input: output is the zero vector
inline constexpr StarStatus kStarNoTable = 16u;      ///< no active table: output is the zero vector
/// The arithmetic produced no finite unit vector (the floating runtimes'
/// last check; a validated table cannot cause it on the detector, see
/// flight/table_plausibility.hpp): the output is not to be used.
inline constexpr StarStatus kStarNumericalFault = 32u;
/// The frame's temperature lies outside the table's calibrated range by
/// more than the allowed extrapolation margin: the optics were evaluated at
/// the nearest temperature the table allows (thermal block only).
inline constexpr StarStatus kStarTemperatureOutsideCalibration = 64u;
/// The table has a temperature model but the star was corrected without a
/// frame's optics (plain correct_star / correct_batch / correct_frame): the
/// vector is the one at the table's reference temperature, which is right
/// only when the optics are at that temperature (docs/conventions.md).
inline constexpr StarStatus kStarReferenceTemperature = 128u;

/// The name of each StarStatus bit, in bit order: the one list that `apply`'s
/// status_names column and docs/conventions.md are checked against.
struct StarStatusBit {
  StarStatus bit;
  const char* name;
};
inline constexpr StarStatusBit kStarStatusBits[] = {
    {kStarExtrapolated, "extrapolated"}, {kStarFlaggedCell, "flagged_cell"}, {kStarOffDetector, "off_detector"},
    {kStarNonFinite, "non_finite"},      {kStarNoTable, "no_table"},
    {kStarNumericalFault, "numerical_fault"},
    {kStarTemperatureOutsideCalibration, "temperature_outside_calibration"},
    {kStarReferenceTemperature, "reference_temperature"},
};
/// How many StarStatus bits there are (the entries of kStarStatusBits).
inline constexpr std::uint8_t kStarStatusBitCount = 8u;
static_assert(sizeof kStarStatusBits / sizeof kStarStatusBits[0] == kStarStatusBitCount, "one name per bit");

namespace detail {
constexpr StarStatus all_star_status_bits() {
  StarStatus all = 0u;
  for (const StarStatusBit& b : kStarStatusBits) all = static_cast<StarStatus>(all | b.bit);
  return all;
}
}  // namespace detail
/// Every StarStatus bit the runtime sets (a status outside it is a fault of the runtime).
inline constexpr StarStatus kStarAllBits = detail::all_star_status_bits();

}  // namespace starcal::common
