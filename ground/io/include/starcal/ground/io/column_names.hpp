// A file's own names for the columns the readers expect, and the unit of its
// turntable angles: `--columns azimuth_deg=AZ,elevation_deg=EL,x_px=X,y_px=Y`
// and `--angle-unit deg|rad|arcsec` (docs/conventions.md). A lab's logger
// writes its own header and often radians; the readers then look up the
// file's names and convert the angles to degrees before anything else.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace starcal::ground {

/// Expected column name -> the name the file uses for it.
struct ColumnNames {
  std::vector<std::pair<std::string, std::string>> renames;
  /// The file's name for `expected` (itself when not renamed).
  std::string_view in_file(std::string_view expected) const;
};

/// Parses "expected=in_file,..." against the names a command reads
/// (`known`). Throws std::invalid_argument naming what is wrong (the caller
/// prefixes the option's name): no '=', an empty name, a name the command
/// does not read, one named twice.
ColumnNames parse_column_names(std::string_view spec, std::span<const std::string_view> known);

enum class AngleUnit { degree, radian, arcsecond };

/// "deg", "rad" or "arcsec"; throws std::invalid_argument otherwise.
AngleUnit parse_angle_unit(std::string_view name);

/// An angle in `unit` as degrees.
double angle_in_degrees(double value, AngleUnit unit);

/// How a turntable CSV names its columns and writes its angles.
struct TurntableFormat {
  ColumnNames columns;
  AngleUnit angle_unit = AngleUnit::degree;
};

/// Whether two header names are the same column: case and surrounding
/// blanks do not count ("X_PX " is x_px).
bool same_column_name(std::string_view a, std::string_view b);

}  // namespace starcal::ground
