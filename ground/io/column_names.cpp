#include "starcal/ground/io/column_names.hpp"

#include <cctype>
#include <numbers>
#include <stdexcept>

namespace starcal::ground {

namespace {

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string joined(std::span<const std::string_view> names) {
  std::string s;
  for (const auto n : names) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
}

}  // namespace

bool same_column_name(std::string_view a, std::string_view b) {
  a = trimmed(a);
  b = trimmed(b);
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::tolower(static_cast<unsigned char>(a[k])) != std::tolower(static_cast<unsigned char>(b[k]))) return false;
  }
  return true;
}

std::string_view ColumnNames::in_file(std::string_view expected) const {
  for (const auto& [from, to] : renames) {
    if (from == expected) return to;
  }
  return expected;
}

ColumnNames parse_column_names(std::string_view spec, std::span<const std::string_view> known) {
  ColumnNames out;
  std::size_t start = 0;
  while (start <= spec.size()) {
    std::size_t comma = spec.find(',', start);
    if (comma == std::string_view::npos) comma = spec.size();
    const std::string_view item = trimmed(spec.substr(start, comma - start));
    start = comma + 1;
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) {
      throw std::invalid_argument("'" + std::string(item) + "' is not EXPECTED=NAME (e.g. azimuth_deg=AZ)");
    }
    const std::string_view expected = trimmed(item.substr(0, eq));
    const std::string_view name = trimmed(item.substr(eq + 1));
    if (expected.empty() || name.empty()) throw std::invalid_argument("empty name in '" + std::string(item) + "'");
    bool is_known = false;
    for (const auto k : known) is_known = is_known || k == expected;
    if (!is_known) {
      throw std::invalid_argument("'" + std::string(expected) + "' is not a column this command reads (" +
                                  joined(known) + ")");
    }
    for (const auto& [from, to] : out.renames) {
      if (from == expected) throw std::invalid_argument("'" + std::string(expected) + "' is named twice");
    }
    out.renames.emplace_back(std::string(expected), std::string(name));
  }
  return out;
}

AngleUnit parse_angle_unit(std::string_view name) {
  if (name == "deg") return AngleUnit::degree;
  if (name == "rad") return AngleUnit::radian;
  if (name == "arcsec") return AngleUnit::arcsecond;
  throw std::invalid_argument("must be deg, rad or arcsec, not '" + std::string(name.substr(0, 40)) + "'");
}

double angle_in_degrees(double value, AngleUnit unit) {
  switch (unit) {
    case AngleUnit::radian: return value * (180.0 / std::numbers::pi);
    case AngleUnit::arcsecond: return value / 3600.0;
    case AngleUnit::degree: break;
  }
  return value;
}

}  // namespace starcal::ground
