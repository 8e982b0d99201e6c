// A CSV file kept whole: the header names and every field of every data row
// as text, so that `apply` can write each input column back unchanged. Fields
// may be quoted ("a, b", "say ""hi""") as RFC 4180 writes them; csv_field()
// quotes on output exactly when a field needs it, so a file round-trips.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "starcal/ground/io/csv.hpp"

namespace starcal::ground {

struct CsvRecords {
  std::string name;                             ///< file name for messages
  std::vector<std::string> header;              ///< column names, unquoted and trimmed
  std::vector<std::vector<std::string>> rows;   ///< rows[r][c], unquoted (unquoted fields trimmed)
  std::vector<std::size_t> line_numbers;        ///< 1-based line of each data row
  std::size_t header_line = 0;
};

/// Same acceptance rules as read_numeric_csv (comments, blank lines, BOM,
/// CRLF, one header, equal field counts), plus quoted fields; a quoted field
/// may not span lines. A file with a header and no data rows is accepted
/// here (the numeric view refuses it). Throws std::runtime_error("PATH:LINE: reason").
CsvRecords read_csv_records_text(std::string_view text, std::string_view name_for_errors);
CsvRecords read_csv_records(const std::filesystem::path& path);

/// The named columns as numbers, with read_numeric_csv's checks and messages
/// (missing or duplicated column, empty field, not a number, not finite, no
/// data rows).
CsvColumns numeric_columns(const CsvRecords& records, std::span<const std::string_view> required_columns);

/// One field as CSV text: quoted (inner quotes doubled) when it holds a comma,
/// a quote, a line break or leading/trailing blanks; as is otherwise.
std::string csv_field(std::string_view field);

}  // namespace starcal::ground
