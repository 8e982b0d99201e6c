// Campaign and validation rows that carry a temperature (a `temperature_c`
// column, °C, per row), and their grouping into temperature plateaus: the
// thermal-vacuum campaign holds the tracker at a few temperatures and
// measures the lattice at each.
//
// The plateau rule: the rows of every file, sorted by temperature, start a
// new plateau where a row is at least kPlateauGapC warmer than the row
// before it; a plateau whose rows then span more than kPlateauSpreadC is
// refused at the row that breaks it. So plateaus are at least 5 °C apart
// and each spans at most 2 °C; temperatures between those (a drift, a ramp)
// say no plateau and are refused rather than split at a guess.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/io/turntable_rows.hpp"

namespace starcal::ground {

inline constexpr const char* kTemperatureColumn = "temperature_c";
/// Temperatures are read in [kMinTemperatureC, kMaxTemperatureC] °C.
inline constexpr double kMinTemperatureC = -100.0;
inline constexpr double kMaxTemperatureC = 150.0;
inline constexpr double kPlateauGapC = 5.0;     ///< smallest gap between two plateaus
inline constexpr double kPlateauSpreadC = 2.0;  ///< largest spread within one plateau, by default

/// The rows of one campaign or validation file, angles wrapped.
struct TemperatureRows {
  std::string source;
  std::vector<TurntableRow> rows;
  std::vector<std::size_t> lines;
  bool has_temperature = false;
  std::vector<double> temperature_c;  ///< per row, when has_temperature
};

/// Reads a file with the campaign columns and, when its header names it,
/// `temperature_c` (finite, in range, else "PATH:LINE: reason").
TemperatureRows read_temperature_rows(const std::filesystem::path& path, const TurntableFormat& format = {});
TemperatureRows parse_temperature_rows_text(std::string_view text, std::string_view name,
                                            const TurntableFormat& format = {});

/// One temperature plateau: rows of one or more files.
struct Plateau {
  bool known_temperature = false;  ///< false: no temperature column (one file)
  double temperature_c = 0.0;      ///< mean of the rows' temperatures
  double min_c = 0.0, max_c = 0.0;
  std::vector<TurntableRow> rows;
  std::vector<std::size_t> lines;
  std::vector<double> row_temperature_c;  ///< per row, when known_temperature
  std::vector<std::string> sources;  ///< contributing files, in the order given
  /// For messages: the file, or the files joined by " + " (the lines are
  /// then those of the files, in that order).
  std::string source() const;
};

/// Groups the rows of every file into plateaus (coldest first). One file
/// without the column is one plateau at an unknown temperature. Refused
/// ("FILE:LINE: reason"): files with and without the column together,
/// several files without it, a plateau spread beyond kPlateauSpreadC.
/// `width_c` is the largest spread of one plateau (`--plateau-width-c`).
std::vector<Plateau> group_plateaus(std::span<const TemperatureRows> files, double width_c = kPlateauSpreadC);

/// A validation set whose points may carry a temperature: the rows grouped
/// into plateaus by the same rule, then into points per plateau
/// (group_points); a point's temperature is the mean of its rows'.
struct TemperatureValidation {
  bool has_temperature = false;
  std::vector<TurntablePoint> points;
  std::vector<double> temperature_c;  ///< per point, when has_temperature
  std::vector<double> plateau_c;      ///< per point: its plateau's temperature (figures are grouped by it)
};
TemperatureValidation read_temperature_validation(const std::filesystem::path& path, double angle_tolerance_deg = 1e-3,
                                                  const TurntableFormat& format = {},
                                                  double plateau_width_c = kPlateauSpreadC);

}  // namespace starcal::ground
