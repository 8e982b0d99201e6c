// `--columns EXPECTED=NAME,...` and `--angle-unit deg|rad|arcsec`: how a
// turntable CSV names its columns and writes its angles, the same options
// for every command that reads one (ground/io/column_names.hpp). A bad value
// is refused while the command line is read, before anything runs.
#pragma once

#include <CLI/CLI.hpp>

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

#include "command.hpp"
#include "starcal/ground/io/column_names.hpp"

namespace starcal::app {

/// The columns of a turntable CSV that --columns may rename.
inline constexpr std::array<std::string_view, 5> kTurntableColumnNames{"azimuth_deg", "elevation_deg", "x_px", "y_px",
                                                                       "temperature_c"};

/// Adds --columns (checked against `known`) to `sub`.
inline void add_columns_option(CLI::App* sub, std::string& columns, std::span<const std::string_view> known,
                               const std::string& help) {
  const std::vector<std::string_view> names(known.begin(), known.end());
  sub->add_option("--columns", columns, help)
      ->check(CLI::Validator(
          [names](std::string& spec) -> std::string {
            try {
              (void)starcal::ground::parse_column_names(spec, names);
            } catch (const std::invalid_argument& e) {
              return e.what();
            }
            return {};
          },
          "EXPECTED=NAME,..."));
}

inline void add_turntable_format_options(CLI::App* sub, std::string& columns, std::string& angle_unit) {
  add_columns_option(sub, columns, kTurntableColumnNames,
                     "the file's own names of the turntable CSV columns, e.g. "
                     "azimuth_deg=AZ,elevation_deg=EL,x_px=X,y_px=Y (every turntable CSV the command reads)");
  sub->add_option("--angle-unit", angle_unit, "unit of the turntable angles in the files: deg, rad or arcsec")
      ->check(CLI::Validator(
          [](std::string& name) -> std::string {
            try {
              (void)starcal::ground::parse_angle_unit(name);
            } catch (const std::invalid_argument& e) {
              return e.what();
            }
            return {};
          },
          "deg|rad|arcsec"))
      ->capture_default_str();
}

inline starcal::ground::TurntableFormat turntable_format(const std::string& columns, const std::string& angle_unit) {
  starcal::ground::TurntableFormat f;
  try {
    if (!columns.empty()) f.columns = starcal::ground::parse_column_names(columns, kTurntableColumnNames);
  } catch (const std::invalid_argument& e) {
    throw CommandError(std::string("--columns: ") + e.what());
  }
  try {
    f.angle_unit = starcal::ground::parse_angle_unit(angle_unit);
  } catch (const std::invalid_argument& e) {
    throw CommandError(std::string("--angle-unit: ") + e.what());
  }
  return f;
}

}  // namespace starcal::app
