// Ground-side helpers around the packed table: reading a table file,
// scalar-kind names, and the human-readable description `starcal inspect`
// prints. The bytes are checked by the flight decoder itself (no second
// parser); only the raw header fields are read through common/.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/common/thermal_model.hpp"

namespace starcal::ground {

/// "f64", "f32", "fixed" (or "unknown(N)").
std::string scalar_kind_name(std::uint8_t kind);
/// Parses "f64" | "f32" | "fixed".
std::optional<common::ScalarKind> parse_scalar_kind(std::string_view name);

/// The whole file; throws std::runtime_error("PATH: reason") when it cannot be
/// read, is longer than the format's largest table, or holds bytes after the
/// table its header describes.
std::vector<std::uint8_t> read_table_file(const std::filesystem::path& path);

/// Validation of the bytes by the flight decoder, per runtime scalar.
struct TableCheck {
  common::TableStatus as_f64 = common::TableStatus::kOk;
  common::TableStatus as_f32 = common::TableStatus::kOk;
  common::TableStatus as_fixed = common::TableStatus::kOk;
  /// The verdict: the decoder status for the table's own stored kind's
  /// natural runtime (f64 -> double, f32 -> float, fixed -> fixed point), or
  /// the header status when the kind is unreadable.
  common::TableStatus status = common::TableStatus::kOk;
};
TableCheck check_table(std::span<const std::uint8_t> bytes);

/// The temperature model of a version-2 table's thermal block, read from the
/// stored numbers; nullopt when the table has none (or it is malformed: the
/// decoder's verdict says why).
std::optional<common::ThermalModel> read_thermal_block(std::span<const std::uint8_t> bytes);

/// The recalibration block of a version-2 table (what `recalibrate` wrote:
/// the base table and the change of optics), read from its bytes; nullopt
/// when the table has none (or it is malformed).
struct RecalibrationBlock {
  bool from_table = false;  ///< false: recalibrated from a nominal pinhole
  std::uint32_t base_crc32 = 0;
  std::uint32_t base_bytes = 0;
  double df_px = 0.0, dx0_px = 0.0, dy0_px = 0.0, radial_px = 0.0;
};
std::optional<RecalibrationBlock> read_recalibration_block(std::span<const std::uint8_t> bytes);

/// Every header field, the mesh, a coefficient summary and the verdict.
std::string describe_table(std::span<const std::uint8_t> bytes, const TableCheck& check);

/// The smallest store that holds a table of nx x ny mesh nodes, as one line
/// of text (after "store capacity"): the C++ TableStore<Scalar, nx, ny> and
/// the smallest STARCAL_C_CAPACITY (10, 16, 32) of the C interface.
std::string store_capacity_text(unsigned nx, unsigned ny);

}  // namespace starcal::ground
