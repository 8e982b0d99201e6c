// Identified stars for a recalibration: one row per star of an exposure
// (docs/conventions.md, "Star observations"), read through the project's CSV
// reader, every value checked (finite, in range) with its file and line.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace starcal::ground {

struct StarRow {
  std::size_t file = 0;  ///< index into StarObservations::files
  std::size_t line = 0;  ///< 1-based line in that file
  long long frame = 0;   ///< exposure id within its file
  double x_px = 0.0, y_px = 0.0;
  double ra_deg = 0.0, dec_deg = 0.0;            ///< catalogue place (ICRS, catalogue epoch)
  double pmra_mas_yr = 0.0, pmdec_mas_yr = 0.0;  ///< μα·cos δ, μδ (0 without the columns)
  bool has_time = false;                          ///< time_utc or epoch_jyear given
  double utc_jd1 = 0.0, utc_jd2 = 0.0;            ///< the time as a two-part Julian date (UTC)
  bool has_utc = false;                           ///< from time_utc (needed for refraction)
  Eigen::Vector3d velocity_km_s = Eigen::Vector3d::Zero();  ///< observer, BCRS
  double temperature_c = 0.0;
};

struct StarObservations {
  std::vector<std::string> files;
  std::vector<StarRow> rows;
  bool has_velocity = false;     ///< every row has vx_km_s, vy_km_s, vz_km_s
  bool has_proper_motion = false;
  bool has_time = false;         ///< every row has a time
  bool has_temperature = false;  ///< every row has temperature_c
};

/// Reads every file (the rows of all of them; frames are per file). Throws
/// std::runtime_error("FILE:LINE: reason") on any bad value; a mix of files
/// with and without an optional column group is refused.
StarObservations read_star_observations(std::span<const std::filesystem::path> paths);

/// "2019-07-29T21:30:00Z" (seconds may have a fraction; "Z" or none; 'T' or
/// a blank) as a two-part UTC Julian date; false when the text is not that.
bool parse_iso8601_utc(const std::string& text, double& jd1, double& jd2);

/// Julian date (TT ~ UTC here) of a Julian epoch, two parts.
void julian_epoch_to_jd(double epoch_jyear, double& jd1, double& jd2);

}  // namespace starcal::ground
