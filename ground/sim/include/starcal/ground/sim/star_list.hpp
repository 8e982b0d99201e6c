// The bright-star list the orbit simulator observes: every Hipparcos star to
// visual magnitude 6 (5044 stars), from the d3-celestial package
// (BSD-3-Clause), committed as ground/sim/data/bright_stars.csv and compiled
// into the binary (ground/sim/data/README.md says where it comes from and
// how it was converted). Places are ICRS at the list's epoch; the list has
// no proper motions, so ListedStar carries zeros and the list says so.
#pragma once

#include <string_view>
#include <vector>

namespace starcal::ground {

struct ListedStar {
  int hip = 0;              ///< Hipparcos number
  double ra_deg = 0.0;      ///< right ascension, ICRS, at StarList::epoch_jyear, [0, 360)
  double dec_deg = 0.0;     ///< declination, ICRS, [-90, 90]
  double mag = 0.0;         ///< visual magnitude
  double pmra_mas_yr = 0.0;   ///< proper motion in right ascension, μα·cos δ, mas per Julian year
  double pmdec_mas_yr = 0.0;  ///< proper motion in declination, mas per Julian year
};

struct StarList {
  std::vector<ListedStar> stars;
  double epoch_jyear = 2000.0;     ///< Julian epoch of the places
  bool has_proper_motion = false;  ///< whether the pm columns were in the file
};

/// Parses a star list: '#' comments, a header with hip, ra_deg, dec_deg, mag
/// and optionally pmra_mas_yr, pmdec_mas_yr (both or neither), one star a
/// row; read through the project's CSV reader. Throws std::runtime_error
/// "NAME:LINE: reason" for a Hipparcos number that is not a positive whole
/// number or repeats, a place out of range, a magnitude outside [-2, 20].
StarList parse_star_list(std::string_view csv_text, std::string_view name_for_errors, double epoch_jyear);

/// The committed list's text, compiled into the binary (generated source).
std::string_view bright_star_list_csv();

/// The committed list, parsed once (epoch J2000.0).
const StarList& bright_star_list();

}  // namespace starcal::ground
