// The bright-star list (see star_list.hpp).
#include "starcal/ground/sim/star_list.hpp"

#include <cmath>
#include <string>
#include <unordered_set>

#include "starcal/ground/io/csv.hpp"
#include "starcal/ground/io/input_error.hpp"

namespace starcal::ground {

StarList parse_star_list(std::string_view text, std::string_view name, double epoch_jyear) {
  static constexpr std::string_view kRequired[] = {"hip", "ra_deg", "dec_deg", "mag"};
  static constexpr std::string_view kOptional[] = {"pmra_mas_yr", "pmdec_mas_yr"};
  std::vector<bool> present;
  const CsvColumns c = read_numeric_csv_text(text, name, kRequired, kOptional, present);
  if (present[0] != present[1]) {
    fail_at(name, 0, "pmra_mas_yr and pmdec_mas_yr go together: the list has one without the other");
  }
  StarList list;
  list.epoch_jyear = epoch_jyear;
  list.has_proper_motion = present[0];
  list.stars.reserve(c.rows());
  std::unordered_set<int> seen;
  for (std::size_t r = 0; r < c.rows(); ++r) {
    const std::size_t line = c.line_numbers[r];
    const double hip = c.columns[0][r];
    if (!(hip >= 1.0 && hip <= 2e9 && hip == std::floor(hip))) {
      fail_at(name, line, "column 'hip': " + number_text(hip) + " is not a positive whole number");
    }
    ListedStar s;
    s.hip = static_cast<int>(hip);
    s.ra_deg = c.columns[1][r];
    s.dec_deg = c.columns[2][r];
    s.mag = c.columns[3][r];
    if (!(s.ra_deg >= 0.0 && s.ra_deg < 360.0)) {
      fail_at(name, line, "column 'ra_deg': " + number_text(s.ra_deg) + " is outside [0, 360)");
    }
    if (!(s.dec_deg >= -90.0 && s.dec_deg <= 90.0)) {
      fail_at(name, line, "column 'dec_deg': " + number_text(s.dec_deg) + " is outside [-90, 90]");
    }
    if (!(s.mag >= -2.0 && s.mag <= 20.0)) {
      fail_at(name, line, "column 'mag': " + number_text(s.mag) + " is outside [-2, 20]");
    }
    if (list.has_proper_motion) {
      s.pmra_mas_yr = c.columns[4][r];
      s.pmdec_mas_yr = c.columns[5][r];
    }
    if (!seen.insert(s.hip).second) fail_at(name, line, "Hipparcos number " + std::to_string(s.hip) + " repeats");
    list.stars.push_back(s);
  }
  return list;
}

const StarList& bright_star_list() {
  static const StarList list = parse_star_list(bright_star_list_csv(), "bright_stars.csv (compiled in)", 2000.0);
  return list;
}

}  // namespace starcal::ground
