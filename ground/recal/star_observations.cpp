// Reading identified stars (star_observations.hpp).
#include "starcal/ground/recal/star_observations.hpp"

#include <erfa.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string_view>

#include "starcal/ground/io/csv.hpp"
#include "starcal/ground/io/csv_records.hpp"
#include "starcal/ground/io/input_error.hpp"

namespace starcal::ground {

namespace {

constexpr double kMaxProperMotionMasYr = 20000.0;  // Barnard's star: 10 400 mas/yr
constexpr double kMaxSpeedKmS = 1000.0;            // Earth's orbit 30 km/s, a low orbit 8 km/s

std::optional<std::size_t> column(const CsvRecords& rec, std::string_view name) {
  for (std::size_t c = 0; c < rec.header.size(); ++c) {
    if (rec.header[c] == name) return c;
  }
  return std::nullopt;
}

struct Columns {
  std::size_t frame = 0, x = 0, y = 0, ra = 0, dec = 0;
  std::optional<std::size_t> pmra, pmdec, time, epoch, vx, vy, vz, temp;
};

Columns find_columns(const CsvRecords& rec) {
  Columns c;
  std::size_t* req[] = {&c.frame, &c.x, &c.y, &c.ra, &c.dec};
  const char* names[] = {"frame", "x_px", "y_px", "ra_deg", "dec_deg"};
  for (int k = 0; k < 5; ++k) {
    const auto at = column(rec, names[k]);
    if (!at) fail_at(rec.name, rec.header_line, std::string("missing column '") + names[k] + "'");
    *req[k] = *at;
  }
  c.pmra = column(rec, "pmra_mas_yr");
  c.pmdec = column(rec, "pmdec_mas_yr");
  c.time = column(rec, "time_utc");
  c.epoch = column(rec, "epoch_jyear");
  c.vx = column(rec, "vx_km_s");
  c.vy = column(rec, "vy_km_s");
  c.vz = column(rec, "vz_km_s");
  c.temp = column(rec, "temperature_c");
  if (c.pmra.has_value() != c.pmdec.has_value()) fail_at(rec.name, rec.header_line, "pmra_mas_yr and pmdec_mas_yr go together");
  const int v = c.vx.has_value() + c.vy.has_value() + c.vz.has_value();
  if (v != 0 && v != 3) fail_at(rec.name, rec.header_line, "the observer velocity needs all of vx_km_s, vy_km_s, vz_km_s");
  if (c.time && c.epoch) fail_at(rec.name, rec.header_line, "give time_utc or epoch_jyear, not both");
  return c;
}

double number(const CsvRecords& rec, std::size_t r, std::size_t c, double lo, double hi) {
  double v = 0.0;
  const std::string& f = rec.rows[r][c];
  if (!parse_finite_double(f, v)) {
    fail_at(rec.name, rec.line_numbers[r], "column '" + rec.header[c] + "': '" + f.substr(0, 40) + "' is not a finite number");
  }
  if (!(v >= lo && v <= hi)) {
    fail_at(rec.name, rec.line_numbers[r],
            "column '" + rec.header[c] + "': " + number_text(v) + " outside [" + number_text(lo) + ", " + number_text(hi) + "]");
  }
  return v;
}

void read_time(const CsvRecords& rec, const Columns& c, std::size_t r, StarRow& s) {
  if (c.time) {
    if (!parse_iso8601_utc(rec.rows[r][*c.time], s.utc_jd1, s.utc_jd2)) {
      fail_at(rec.name, rec.line_numbers[r],
              "column 'time_utc': '" + rec.rows[r][*c.time].substr(0, 40) + "' is not an ISO 8601 UTC time (2019-07-29T21:30:00Z)");
    }
    s.has_time = s.has_utc = true;
  } else if (c.epoch) {
    julian_epoch_to_jd(number(rec, r, *c.epoch, 1000.0, 3000.0), s.utc_jd1, s.utc_jd2);
    s.has_time = true;
  }
}

StarRow read_row(const CsvRecords& rec, const Columns& c, std::size_t r, std::size_t file) {
  StarRow s;
  s.file = file;
  s.line = rec.line_numbers[r];
  const double frame = number(rec, r, c.frame, -9.0e15, 9.0e15);
  if (frame != std::floor(frame)) fail_at(rec.name, s.line, "column 'frame': " + number_text(frame) + " is not a whole number");
  s.frame = static_cast<long long>(frame);
  s.x_px = number(rec, r, c.x, -1.0e6, 1.0e6);
  s.y_px = number(rec, r, c.y, -1.0e6, 1.0e6);
  s.ra_deg = number(rec, r, c.ra, 0.0, 360.0);
  s.dec_deg = number(rec, r, c.dec, -90.0, 90.0);
  if (c.pmra) {
    s.pmra_mas_yr = number(rec, r, *c.pmra, -kMaxProperMotionMasYr, kMaxProperMotionMasYr);
    s.pmdec_mas_yr = number(rec, r, *c.pmdec, -kMaxProperMotionMasYr, kMaxProperMotionMasYr);
  }
  read_time(rec, c, r, s);
  if (c.vx) {
    s.velocity_km_s = {number(rec, r, *c.vx, -kMaxSpeedKmS, kMaxSpeedKmS), number(rec, r, *c.vy, -kMaxSpeedKmS, kMaxSpeedKmS),
                       number(rec, r, *c.vz, -kMaxSpeedKmS, kMaxSpeedKmS)};
    if (s.velocity_km_s.norm() > kMaxSpeedKmS) fail_at(rec.name, s.line, "observer speed above 1000 km/s");
  }
  if (c.temp) s.temperature_c = number(rec, r, *c.temp, -100.0, 150.0);
  return s;
}

}  // namespace

bool parse_iso8601_utc(const std::string& text, double& jd1, double& jd2) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, consumed = 0;
  char sep = 0;
  double sec = 0.0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2d%c%2d:%2d:%lf%n", &y, &mo, &d, &sep, &h, &mi, &sec, &consumed) != 7) return false;
  if (sep != 'T' && sep != ' ') return false;
  const std::string_view rest = std::string_view(text).substr(static_cast<std::size_t>(consumed));
  if (!(rest.empty() || rest == "Z")) return false;
  if (!std::isfinite(sec) || sec < 0.0) return false;
  return eraDtf2d("UTC", y, mo, d, h, mi, sec, &jd1, &jd2) == 0;
}

void julian_epoch_to_jd(double epoch_jyear, double& jd1, double& jd2) { eraEpj2jd(epoch_jyear, &jd1, &jd2); }

StarObservations read_star_observations(std::span<const std::filesystem::path> paths) {
  StarObservations out;
  int groups[4] = {0, 0, 0, 0};  // files with velocity, proper motion, time, temperature
  for (std::size_t f = 0; f < paths.size(); ++f) {
    const CsvRecords rec = read_csv_records(paths[f]);
    if (rec.rows.empty()) fail_at(rec.name, rec.header_line, "no data rows");
    const Columns c = find_columns(rec);
    out.files.push_back(paths[f].string());
    for (std::size_t r = 0; r < rec.rows.size(); ++r) out.rows.push_back(read_row(rec, c, r, f));
    groups[0] += c.vx.has_value();
    groups[1] += c.pmra.has_value();
    groups[2] += c.time.has_value() || c.epoch.has_value();
    groups[3] += c.temp.has_value();
  }
  const char* what[] = {"the observer velocity (vx_km_s, vy_km_s, vz_km_s)", "proper motions (pmra_mas_yr, pmdec_mas_yr)",
                        "a time (time_utc or epoch_jyear)", "temperature_c"};
  const int n = static_cast<int>(paths.size());
  for (int g = 0; g < 4; ++g) {
    if (groups[g] != 0 && groups[g] != n) {
      fail_at(out.files.front(), 0, std::string("some files have ") + what[g] + " and some do not: give it in all or none");
    }
  }
  out.has_velocity = groups[0] == n;
  out.has_proper_motion = groups[1] == n;
  out.has_time = groups[2] == n;
  out.has_temperature = groups[3] == n;
  return out;
}

}  // namespace starcal::ground
