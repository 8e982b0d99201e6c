// A synthetic star catalogue for the sky test (seed §2.2): stars uniform on
// the celestial sphere with a realistic magnitude distribution, down to the
// limiting magnitude that puts a chosen mean number of stars in the field.
//
// Magnitude distribution: the all-sky count of stars brighter than m is taken
// as N(<m) = 6.57·e^(1.08·m) (Liebe, "Accuracy performance of star trackers —
// a tutorial", IEEE TAES 38(2), 2002 — the seed's reference [8]); i.e. the
// number per magnitude grows as 10^(0.47·m). The limiting magnitude m_lim is
// the one for which the expected count in the field's solid angle is the
// requested mean; magnitudes are drawn from that law truncated at m_lim.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace starcal::ground {

struct CatalogStar {
  Eigen::Vector3d direction;  ///< unit vector, inertial frame
  double magnitude = 0.0;
};

/// All-sky number of stars brighter than m (Liebe 2002).
double stars_brighter_than(double magnitude);
/// Magnitude m with stars_brighter_than(m) == count.
double magnitude_for_star_count(double all_sky_count);

/// Solid angle (sr) of a rectangular pinhole field of the given full widths (radians).
double rectangular_fov_solid_angle(double full_width_x_rad, double full_width_y_rad);

struct SyntheticSky {
  std::vector<CatalogStar> stars;
  double limiting_magnitude = 0.0;
  double expected_stars_in_fov = 0.0;
};

/// Draws a whole-sky catalogue whose expected count in a field of solid angle
/// `fov_sr` is `mean_stars_in_fov`. Deterministic in `seed`.
SyntheticSky synthetic_sky(double mean_stars_in_fov, double fov_sr, std::uint64_t seed);

}  // namespace starcal::ground
