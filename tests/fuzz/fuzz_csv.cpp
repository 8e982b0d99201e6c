// libFuzzer target: the strict numeric CSV reader (SPEC §5) that `fit` and
// `apply` use. Beyond "no crash, no sanitizer report", it checks what the
// contract promises:
//  - an accepted file yields finite values, one per required column per row,
//    with increasing 1-based line numbers inside the file;
//  - a refused file throws std::runtime_error "NAME:LINE: reason" (and nothing
//    else: any other exception escapes and counts as a crash);
//  - CRLF line ends and a UTF-8 BOM change nothing: the same values, or the
//    same message.
// Input: byte 0 picks the column set (campaign or apply), the rest is the file.
#include "starcal/ground/io/csv.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace {

constexpr std::string_view kCampaign[] = {"azimuth_deg", "elevation_deg", "x_px", "y_px"};
constexpr std::string_view kApply[] = {"x_px", "y_px"};
constexpr std::string_view kName = "fuzz.csv";

struct Outcome {
  bool ok = false;
  std::string message;
  starcal::ground::CsvColumns value;
};

Outcome run(std::string_view text, std::span<const std::string_view> cols) {
  Outcome o;
  try {
    o.value = starcal::ground::read_numeric_csv_text(text, kName, cols);
    o.ok = true;
  } catch (const std::runtime_error& e) {
    o.message = e.what();
  }
  return o;
}

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_csv invariant violated: %s\n", what);
  __builtin_trap();
}

void check_message(const std::string& m) {
  // "fuzz.csv:<digits>: <reason>"
  const std::string prefix = std::string(kName) + ":";
  if (m.compare(0, prefix.size(), prefix) != 0) finding("message does not start with the file name");
  std::size_t p = prefix.size();
  const std::size_t digits_start = p;
  while (p < m.size() && m[p] >= '0' && m[p] <= '9') ++p;
  if (p == digits_start) finding("message has no line number");
  if (m.compare(p, 2, ": ") != 0 || m.size() <= p + 2) finding("message has no reason");
}

bool same(const Outcome& a, const Outcome& b) {
  if (a.ok != b.ok) return false;
  if (!a.ok) return a.message == b.message;
  if (a.value.line_numbers != b.value.line_numbers) return false;
  if (a.value.columns.size() != b.value.columns.size()) return false;
  for (std::size_t k = 0; k < a.value.columns.size(); ++k) {
    if (a.value.columns[k] != b.value.columns[k]) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool campaign = (data[0] & 1u) == 0;
  std::span<const std::string_view> cols =
      campaign ? std::span<const std::string_view>(kCampaign) : std::span<const std::string_view>(kApply);
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);

  const Outcome plain = run(text, cols);
  std::size_t lines = 1;
  for (char c : text) lines += (c == '\n') ? 1u : 0u;
  if (plain.ok) {
    const auto& v = plain.value;
    if (v.rows() == 0) finding("accepted a file without rows");
    if (v.columns.size() != cols.size()) finding("wrong number of columns");
    for (const auto& c : v.columns) {
      if (c.size() != v.rows()) finding("column length differs from row count");
      for (double x : c) {
        if (!std::isfinite(x)) finding("accepted a non-finite value");
      }
    }
    for (std::size_t r = 0; r < v.rows(); ++r) {
      if (v.line_numbers[r] < 2 || v.line_numbers[r] > lines) finding("line number outside the file");
      if (r > 0 && v.line_numbers[r] <= v.line_numbers[r - 1]) finding("line numbers not increasing");
    }
  } else {
    check_message(plain.message);
  }

  // CRLF: only meaningful when the text has no carriage returns of its own.
  if (text.find('\r') == std::string_view::npos && text.size() < 65536) {
    std::string crlf;
    crlf.reserve(text.size() * 2);
    for (char c : text) {
      if (c == '\n') crlf.push_back('\r');
      crlf.push_back(c);
    }
    if (!same(plain, run(crlf, cols))) finding("CRLF line ends changed the outcome");
  }
  // BOM: prepend one unless the text already begins with one.
  if (text.substr(0, 3) != "\xEF\xBB\xBF") {
    std::string bom = "\xEF\xBB\xBF";
    bom.append(text);
    if (!same(plain, run(bom, cols))) finding("a UTF-8 BOM changed the outcome");
  }
  return 0;
}
