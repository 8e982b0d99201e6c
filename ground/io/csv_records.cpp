#include "starcal/ground/io/csv_records.hpp"
#include "starcal/ground/io/input_error.hpp"
#include "starcal/ground/io/input_file.hpp"

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace starcal::ground {

namespace {


std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string excerpt(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out(s.substr(0, kMax));
  if (s.size() > kMax) out += "...";
  return "'" + out + "'";
}

// Splits one line into fields; a field that starts (after blanks) with a
// quote runs to the matching quote, "" standing for one quote inside.
std::vector<std::string> split_quoted(std::string_view line, std::string_view name, std::size_t line_no) {
  std::vector<std::string> out;
  std::size_t i = 0;
  for (;;) {
    std::size_t j = i;
    while (j < line.size() && (line[j] == ' ' || line[j] == '\t')) ++j;
    if (j < line.size() && line[j] == '"') {
      std::string f;
      std::size_t k = j + 1;
      for (;;) {
        if (k >= line.size()) fail_at(name, line_no, "a quoted field is not closed on its line");
        if (line[k] == '"') {
          if (k + 1 < line.size() && line[k + 1] == '"') {
            f += '"';
            k += 2;
            continue;
          }
          break;
        }
        f += line[k++];
      }
      std::size_t after = k + 1;
      while (after < line.size() && (line[after] == ' ' || line[after] == '\t' || line[after] == '\r')) ++after;
      out.push_back(std::move(f));
      if (after == line.size()) return out;
      if (line[after] != ',') fail_at(name, line_no, "text after a closing quote");
      i = after + 1;
      continue;
    }
    const std::size_t comma = line.find(',', i);
    const std::string_view raw = comma == std::string_view::npos ? line.substr(i) : line.substr(i, comma - i);
    if (raw.find('"') != std::string_view::npos) fail_at(name, line_no, "a quote inside an unquoted field " + excerpt(raw));
    out.emplace_back(trim(raw));
    if (comma == std::string_view::npos) return out;
    i = comma + 1;
  }
}

}  // namespace

CsvRecords read_csv_records_text(std::string_view text, std::string_view name) {
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF) {
    text.remove_prefix(3);
  }
  CsvRecords r;
  r.name = std::string(name);
  bool have_header = false;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (line.find('\0') != std::string_view::npos) fail_at(name, line_no, "NUL byte in text");
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    auto fields = split_quoted(t, name, line_no);
    if (!have_header) {
      r.header = std::move(fields);
      r.header_line = line_no;
      have_header = true;
      continue;
    }
    if (fields.size() != r.header.size()) {
      fail_at(name, line_no,
           "expected " + std::to_string(r.header.size()) + " fields as in the header, found " +
               std::to_string(fields.size()));
    }
    r.rows.push_back(std::move(fields));
    r.line_numbers.push_back(line_no);
  }
  if (!have_header) fail_at(name, line_no == 0 ? 1 : line_no, "empty file: no header row");
  return r;
}

CsvRecords read_csv_records(const std::filesystem::path& path) {
  // The same bounded read as every CSV input: /dev/zero or an endless line ends in a message.
  const std::string text = read_input_file(
      path, {kMaxCsvBytes, kMaxCsvLineBytes, "CSV file", "the largest CSV file read (about 25 million rows)"});
  return read_csv_records_text(text, path.string());
}

CsvColumns numeric_columns(const CsvRecords& rec, std::span<const std::string_view> required) {
  CsvColumns out;
  out.columns.assign(required.size(), {});
  const std::vector<std::string_view> header(rec.header.begin(), rec.header.end());
  const std::vector<std::size_t> index_of = find_header_columns(header, required, rec.name, rec.header_line);
  for (std::size_t r = 0; r < rec.rows.size(); ++r) {
    const std::size_t line = rec.line_numbers[r];
    for (std::size_t k = 0; k < required.size(); ++k) {
      const std::string_view f = rec.rows[r][index_of[k]];
      const std::string col = "column '" + std::string(required[k]) + "': ";
      if (f.empty()) fail_at(rec.name, line, col + "empty field");
      double v = 0.0;
      if (!parse_finite_double(f, v)) {
        double probe = 0.0;
        const char* b = f.data() + (f.front() == '+' ? 1 : 0);
        const auto p = std::from_chars(b, f.data() + f.size(), probe);
        if (p.ec == std::errc{} && p.ptr == f.data() + f.size()) fail_at(rec.name, line, col + excerpt(f) + " is not finite");
        fail_at(rec.name, line, col + excerpt(f) + " is not a number");
      }
      out.columns[k].push_back(v);
    }
    out.line_numbers.push_back(line);
  }
  if (out.line_numbers.empty()) fail_at(rec.name, rec.header_line, "no data rows after the header");
  return out;
}

std::string csv_field(std::string_view f) {
  const bool needs = f.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!f.empty() && (f.front() == ' ' || f.front() == '\t' || f.back() == ' ' || f.back() == '\t'));
  if (!needs) return std::string(f);
  std::string out = "\"";
  for (char c : f) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace starcal::ground
