#include "starcal/ground/io/turntable_rows.hpp"

#include <cstdio>

namespace starcal::ground {

std::string rows_to_csv(const std::vector<TurntableRow>& rows, std::string_view comment) {
  std::string out;
  out.reserve(rows.size() * 48 + 128);
  out += "# ";
  out += comment;
  out += "\nazimuth_deg,elevation_deg,x_px,y_px\n";
  char buf[128];
  for (const auto& r : rows) {
    std::snprintf(buf, sizeof buf, "%.12g,%.12g,%.10f,%.10f\n", r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px);
    out += buf;
  }
  return out;
}

}  // namespace starcal::ground
