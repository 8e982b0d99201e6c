#include "starcal/ground/io/csv.hpp"
#include "starcal/ground/io/input_error.hpp"

#include "starcal/ground/io/column_names.hpp"
#include "starcal/ground/io/input_file.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace starcal::ground {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(trim(line.substr(start)));
      return out;
    }
    out.push_back(trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}


std::string quoted_excerpt(std::string_view s, std::size_t max = 40) {
  std::string out(s.substr(0, max));
  if (s.size() > max) out += "...";
  return "'" + out + "'";
}

/// The header's fields: the first line that is not blank or a comment.
std::vector<std::string_view> header_fields_of(std::string_view text) {
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF) {
    text.remove_prefix(3);
  }
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view t = trim(text.substr(pos, nl - pos));
    pos = nl + 1;
    if (t.empty() || t.front() == '#') continue;
    return split_fields(t);
  }
  return {};
}

}  // namespace

std::vector<std::size_t> find_header_columns(std::span<const std::string_view> header,
                                             std::span<const std::string_view> required, std::string_view name,
                                             std::size_t line) {
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c].empty()) continue;
    for (std::size_t d = 0; d < c; ++d) {
      if (same_column_name(header[c], header[d])) {
        fail_at(name, line, "header has column '" + std::string(header[c]) + "' more than once (fields " +
                                std::to_string(d + 1) + " and " + std::to_string(c + 1) + ")");
      }
    }
  }
  std::vector<std::size_t> index_of(required.size(), 0);
  for (std::size_t k = 0; k < required.size(); ++k) {
    bool found = false;
    for (std::size_t c = 0; c < header.size() && !found; ++c) {
      if (same_column_name(header[c], required[k])) {
        index_of[k] = c;
        found = true;
      }
    }
    if (!found) {
      std::string seen, wanted;
      for (const auto f : header) {
        if (!seen.empty()) seen += ',';
        seen += f;
      }
      for (const auto r : required) {
        if (!wanted.empty()) wanted += ", ";
        wanted += r;
      }
      fail_at(name, line,
              "header lacks required column '" + std::string(required[k]) + "': the header found is " +
                  quoted_excerpt(seen, 80) + ", the names expected are " + wanted +
                  " (case does not count; --columns names other ones, e.g. azimuth_deg=AZ)");
    }
  }
  return index_of;
}

bool parse_finite_double(std::string_view field, double& out) {
  if (field.empty()) return false;
  const char* first = field.data();
  const char* last = field.data() + field.size();
  if (*first == '+') ++first;  // from_chars rejects a leading '+', CSV writers emit it
  // One sign at most: "+-9" is malformed, not -9 (from_chars would take the '-').
  if (first == last || (first != field.data() && (*first == '-' || *first == '+'))) return false;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (ec != std::errc{} || ptr != last || !std::isfinite(v)) return false;
  out = v;
  return true;
}

CsvColumns read_numeric_csv_text(std::string_view text, std::string_view name,
                                 std::span<const std::string_view> required) {
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF) {
    text.remove_prefix(3);
  }
  CsvColumns out;
  out.columns.assign(required.size(), {});
  std::vector<std::size_t> index_of(required.size(), 0);
  std::size_t header_fields = 0;
  bool have_header = false;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (line.size() > kMaxCsvLineBytes) fail_at(name, line_no, "line longer than 1 MiB");
    if (line.find('\0') != std::string_view::npos) fail_at(name, line_no, "NUL byte in text");
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    auto fields = split_fields(t);
    if (!have_header) {
      index_of = find_header_columns(fields, required, name, line_no);
      header_fields = fields.size();
      have_header = true;
      continue;
    }
    if (fields.size() != header_fields) {
      fail_at(name, line_no,
           "expected " + std::to_string(header_fields) + " fields as in the header, found " +
               std::to_string(fields.size()));
    }
    for (std::size_t k = 0; k < required.size(); ++k) {
      const std::string_view f = fields[index_of[k]];
      const std::string col = "column '" + std::string(required[k]) + "': ";
      if (f.empty()) fail_at(name, line_no, col + "empty field");
      double v = 0.0;
      if (!parse_finite_double(f, v)) {
        double probe = 0.0;
        const char* b = f.data() + (f.front() == '+' ? 1 : 0);
        const bool one_sign = !(b != f.data() && b < f.data() + f.size() && (*b == '-' || *b == '+'));
        const auto r = std::from_chars(b, f.data() + f.size(), probe);
        if (one_sign && r.ec == std::errc{} && r.ptr == f.data() + f.size()) {
          fail_at(name, line_no, col + quoted_excerpt(f) + " is not finite");
        }
        fail_at(name, line_no, col + quoted_excerpt(f) + " is not a number");
      }
      out.columns[k].push_back(v);
    }
    out.line_numbers.push_back(line_no);
  }
  if (!have_header) fail_at(name, line_no == 0 ? 1 : line_no, "empty file: no header row");
  if (out.line_numbers.empty()) fail_at(name, line_no, "no data rows after the header");
  return out;
}

CsvColumns read_numeric_csv_text(std::string_view text, std::string_view name,
                                 std::span<const std::string_view> required,
                                 std::span<const std::string_view> optional, std::vector<bool>& present) {
  const std::vector<std::string_view> header = header_fields_of(text);
  std::vector<std::string_view> wanted(required.begin(), required.end());
  present.assign(optional.size(), false);
  for (std::size_t k = 0; k < optional.size(); ++k) {
    for (const auto& field : header) present[k] = present[k] || same_column_name(field, optional[k]);
    if (present[k]) wanted.push_back(optional[k]);
  }
  return read_numeric_csv_text(text, name, wanted);
}

CsvColumns read_numeric_csv(const std::filesystem::path& path, std::span<const std::string_view> required,
                            std::span<const std::string_view> optional, std::vector<bool>& present) {
  const std::string text = read_input_file(
      path, {kMaxCsvBytes, kMaxCsvLineBytes, "CSV file", "the largest CSV file read (about 25 million rows)"});
  return read_numeric_csv_text(text, path.string(), required, optional, present);
}

CsvColumns read_numeric_csv(const std::filesystem::path& path,
                            std::span<const std::string_view> required) {
  const std::string text = read_input_file(
      path, {kMaxCsvBytes, kMaxCsvLineBytes, "CSV file", "the largest CSV file read (about 25 million rows)"});
  return read_numeric_csv_text(text, path.string(), required);
}

}  // namespace starcal::ground
