#include "starcal/ground/io/turntable_rows.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace starcal::ground {

namespace {

/// Whether the rows carry a temperature: all of them or none.
bool rows_carry_temperature(const std::vector<TurntableRow>& rows) {
  const bool with = !rows.empty() && !std::isnan(rows.front().temperature_c);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double t = rows[k].temperature_c;
    if (std::isnan(t) == with) {
      throw std::invalid_argument("rows_to_csv: row " + std::to_string(k) + (with ? " has no" : " has a") +
                                  " temperature, row 0 " + (with ? "has one" : "has none") +
                                  " (a temperature column must be filled on every row)");
    }
    if (with && !std::isfinite(t)) {
      throw std::invalid_argument("rows_to_csv: row " + std::to_string(k) + ": the temperature is infinite");
    }
  }
  return with;
}

}  // namespace

std::string rows_to_csv(const std::vector<TurntableRow>& rows, std::string_view comment) {
  const bool with_temperature = rows_carry_temperature(rows);
  std::string out;
  out.reserve(rows.size() * (with_temperature ? 58 : 48) + 128);
  out += "# ";
  out += comment;
  out += with_temperature ? "\nazimuth_deg,elevation_deg,x_px,y_px,temperature_c\n"
                          : "\nazimuth_deg,elevation_deg,x_px,y_px\n";
  char buf[160];
  for (const auto& r : rows) {
    if (with_temperature) {
      std::snprintf(buf, sizeof buf, "%.12g,%.12g,%.10f,%.10f,%.4f\n", r.azimuth_deg, r.elevation_deg, r.x_px,
                    r.y_px, r.temperature_c);
    } else {
      std::snprintf(buf, sizeof buf, "%.12g,%.12g,%.10f,%.10f\n", r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px);
    }
    out += buf;
  }
  return out;
}

}  // namespace starcal::ground
