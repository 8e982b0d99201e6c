// Strict numeric CSV reading for the campaign, validation and apply files
// (docs/ground-fitter.md). Every error names the file (or the name given), the 1-based line
// and the reason, e.g. "campaign.csv:17: column 'x_px': 'abc' is not a number".
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace starcal::ground {

/// The required columns of a numeric CSV, in the order they were requested.
struct CsvColumns {
  /// columns[k][r]: value of required column k in data row r.
  std::vector<std::vector<double>> columns;
  /// line_numbers[r]: 1-based line of data row r in the file (for messages).
  std::vector<std::size_t> line_numbers;
  std::size_t rows() const { return line_numbers.size(); }
};

/// Reads `path`. Accepted: '#' comment lines (after optional leading blanks),
/// blank lines, a UTF-8 BOM, CRLF line ends. The first other line is the
/// header; columns are found by name (order free, extra columns ignored,
/// case and surrounding blanks ignored, find_header_columns). Missing or duplicated required columns, rows
/// with the wrong field count, empty fields, non-numbers, trailing junk, NaN
/// and infinities are errors. A file without data rows is an error.
/// Throws std::runtime_error("PATH:LINE: reason").
CsvColumns read_numeric_csv(const std::filesystem::path& path,
                            std::span<const std::string_view> required_columns);

/// The same on text in memory; `name_for_errors` stands in for the path.
CsvColumns read_numeric_csv_text(std::string_view text, std::string_view name_for_errors,
                                 std::span<const std::string_view> required_columns);

/// The same with optional columns: each one the header names is read as
/// strictly as a required one and appended after the required columns (in
/// the order asked); present[k] says whether optional column k was found.
CsvColumns read_numeric_csv(const std::filesystem::path& path, std::span<const std::string_view> required_columns,
                            std::span<const std::string_view> optional_columns, std::vector<bool>& present);
CsvColumns read_numeric_csv_text(std::string_view text, std::string_view name_for_errors,
                                 std::span<const std::string_view> required_columns,
                                 std::span<const std::string_view> optional_columns, std::vector<bool>& present);

/// The index in `header` of each required column. Names match whatever
/// their case and surrounding blanks. Refused ("NAME:LINE: reason"): a name
/// the header holds twice (any column, not only the required ones), a
/// required column it lacks (the message shows the header found and the
/// names expected).
std::vector<std::size_t> find_header_columns(std::span<const std::string_view> header,
                                             std::span<const std::string_view> required, std::string_view name,
                                             std::size_t line);

/// Strict parse of one number (std::from_chars, whole field, finite).
/// Returns false on any failure.
bool parse_finite_double(std::string_view field, double& out);

}  // namespace starcal::ground
