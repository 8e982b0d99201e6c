#include "starcal/ground/core/thermal_plateaus.hpp"
#include "starcal/ground/io/input_error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <string_view>

#include "starcal/ground/io/csv.hpp"

namespace starcal::ground {

namespace {




TemperatureRows rows_of(const CsvColumns& csv, const std::vector<bool>& present, std::string_view name,
                        const TurntableFormat& format) {
  TemperatureRows out;
  out.source = std::string(name);
  out.rows = turntable_rows_of(csv, format);
  out.lines = csv.line_numbers;
  out.has_temperature = present[0];
  if (out.has_temperature) {
    out.temperature_c = csv.columns[4];
    for (std::size_t r = 0; r < csv.rows(); ++r) {
      const double t = out.temperature_c[r];
      if (!(t >= kMinTemperatureC && t <= kMaxTemperatureC)) {
        fail_at(name, out.lines[r],
             "column 'temperature_c': " + number_text(t) + " degC is out of range: temperatures are read in [" +
                 number_text(kMinTemperatureC) + ", " + number_text(kMaxTemperatureC) + "] degC");
      }
    }
  }
  wrap_turntable_angles(out.rows, out.lines, name);
  return out;
}

/// A row of one of the files, for sorting by temperature.
struct RowRef {
  std::size_t file = 0, row = 0;
  double t = 0.0;
};

/// The plateaus of rows (refs sorted by temperature): [begin, end) ranges.
std::vector<std::pair<std::size_t, std::size_t>> split_plateaus(std::span<const RowRef> refs,
                                                                std::span<const TemperatureRows> files, double width_c) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t begin = 0;
  for (std::size_t k = 1; k <= refs.size(); ++k) {
    if (k < refs.size() && refs[k].t - refs[k - 1].t < kPlateauGapC) {
      if (refs[k].t - refs[begin].t > width_c) {
        const auto& a = files[refs[begin].file];
        const auto& b = files[refs[k].file];
        fail_at(b.source, b.lines[refs[k].row],
             "temperature_c " + number_text(refs[k].t) + " degC is " + number_text(refs[k].t - refs[begin].t) +
                 " degC from the coldest row of its plateau (" + a.source + ":" +
                 std::to_string(a.lines[refs[begin].row]) + ", " + number_text(refs[begin].t) +
                 " degC) with no gap of " + number_text(kPlateauGapC) + " degC between: a plateau spans at most " +
                 number_text(width_c) + " degC (--plateau-width-c) and plateaus are at least " + number_text(kPlateauGapC) +
                 " degC apart");
      }
      continue;
    }
    out.emplace_back(begin, k);
    begin = k;
  }
  return out;
}

/// Mean temperature of the rows of each point (rows within the angle
/// tolerance of its pose), through the rows sorted by azimuth.
std::vector<double> point_temperatures(const Plateau& p, const std::vector<TurntablePoint>& points, double tol) {
  std::vector<std::size_t> order(p.rows.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.rows[a].azimuth_deg < p.rows[b].azimuth_deg; });
  std::vector<double> out;
  out.reserve(points.size());
  for (const auto& q : points) {
    auto it = std::lower_bound(order.begin(), order.end(), q.azimuth_deg - tol,
                               [&](std::size_t k, double az) { return p.rows[k].azimuth_deg < az; });
    double sum = 0.0;
    std::size_t n = 0;
    for (; it != order.end() && p.rows[*it].azimuth_deg <= q.azimuth_deg + tol; ++it) {
      if (std::abs(p.rows[*it].elevation_deg - q.elevation_deg) > tol) continue;
      sum += p.row_temperature_c[*it];
      ++n;
    }
    out.push_back(n > 0 ? sum / static_cast<double>(n) : p.temperature_c);
  }
  return out;
}

}  // namespace

std::string Plateau::source() const {
  std::string s;
  for (const auto& f : sources) s += (s.empty() ? "" : " + ") + f;
  return s;
}

TemperatureRows read_temperature_rows(const std::filesystem::path& path, const TurntableFormat& format) {
  std::vector<bool> present;
  const auto columns = turntable_columns(format);
  const std::array<std::string_view, 1> optional{format.columns.in_file(kTemperatureColumn)};
  const CsvColumns csv = read_numeric_csv(path, columns, optional, present);
  return rows_of(csv, present, path.string(), format);
}

TemperatureRows parse_temperature_rows_text(std::string_view text, std::string_view name, const TurntableFormat& format) {
  std::vector<bool> present;
  const auto columns = turntable_columns(format);
  const std::array<std::string_view, 1> optional{format.columns.in_file(kTemperatureColumn)};
  const CsvColumns csv = read_numeric_csv_text(text, name, columns, optional, present);
  return rows_of(csv, present, name, format);
}

std::vector<Plateau> group_plateaus(std::span<const TemperatureRows> files, double width_c) {
  if (files.empty()) throw std::invalid_argument("group_plateaus: no files");
  const TemperatureRows* with = nullptr;
  const TemperatureRows* without = nullptr;
  std::size_t count_without = 0;
  for (const auto& f : files) {
    if (f.has_temperature) {
      if (with == nullptr) with = &f;
    } else {
      if (without == nullptr) without = &f;
      ++count_without;
    }
  }
  if (with != nullptr && without != nullptr) {
    fail_at(without->source, without->lines.empty() ? 0 : without->lines.front(),
         "no temperature_c column, but " + with->source +
             " has one: give every campaign file its temperature_c column, or none");
  }
  if (count_without > 1) {
    fail_at(files[1].source, files[1].lines.empty() ? 0 : files[1].lines.front(),
         "several campaign files without a temperature_c column: the plateaus of a temperature model are told apart "
         "by that column");
  }
  if (without != nullptr) {
    Plateau p;
    p.rows = without->rows;
    p.lines = without->lines;
    p.sources = {without->source};
    return {p};
  }
  std::vector<RowRef> refs;
  for (std::size_t f = 0; f < files.size(); ++f) {
    for (std::size_t r = 0; r < files[f].rows.size(); ++r) refs.push_back({f, r, files[f].temperature_c[r]});
  }
  // Stable: within a plateau, rows keep their file and line order.
  std::stable_sort(refs.begin(), refs.end(), [](const RowRef& a, const RowRef& b) { return a.t < b.t; });
  std::vector<Plateau> out;
  for (const auto& [begin, end] : split_plateaus(refs, files, width_c)) {
    std::vector<RowRef> part(refs.begin() + static_cast<std::ptrdiff_t>(begin), refs.begin() + static_cast<std::ptrdiff_t>(end));
    std::stable_sort(part.begin(), part.end(), [](const RowRef& a, const RowRef& b) {
      return a.file != b.file ? a.file < b.file : a.row < b.row;
    });
    Plateau p;
    p.known_temperature = true;
    p.min_c = refs[begin].t;
    p.max_c = refs[end - 1].t;
    double sum = 0.0;
    for (const auto& r : part) {
      p.rows.push_back(files[r.file].rows[r.row]);
      p.lines.push_back(files[r.file].lines[r.row]);
      p.row_temperature_c.push_back(r.t);
      sum += r.t;
      if (p.sources.empty() || p.sources.back() != files[r.file].source) p.sources.push_back(files[r.file].source);
    }
    p.temperature_c = sum / static_cast<double>(part.size());
    out.push_back(std::move(p));
  }
  return out;
}

TemperatureValidation read_temperature_validation(const std::filesystem::path& path, double tol,
                                                  const TurntableFormat& format, double plateau_width_c) {
  const TemperatureRows rows = read_temperature_rows(path, format);
  TemperatureValidation out;
  out.has_temperature = rows.has_temperature;
  const std::vector<Plateau> plateaus = group_plateaus(std::span<const TemperatureRows>(&rows, 1), plateau_width_c);
  for (const auto& p : plateaus) {
    const std::vector<TurntablePoint> points = group_points(p.rows, p.lines, tol);
    out.points.insert(out.points.end(), points.begin(), points.end());
    if (!out.has_temperature) continue;
    const std::vector<double> t = point_temperatures(p, points, tol);
    out.temperature_c.insert(out.temperature_c.end(), t.begin(), t.end());
    out.plateau_c.insert(out.plateau_c.end(), points.size(), p.temperature_c);
  }
  return out;
}

}  // namespace starcal::ground
