// From a catalogue place to the direction the tracker sees, by ERFA (the C
// port of the IAU SOFA routines): proper motion to the epoch of observation
// (eraPmsafe), relativistic stellar aberration from the observer's velocity
// (eraAb), or, for a ground night-sky session, the observed place with
// refraction (eraAtco13: the Earth's own motion from its ephemeris,
// refraction from the site's pressure and temperature).
#pragma once

#include <Eigen/Core>

#include <optional>
#include <vector>

#include "starcal/ground/recal/star_observations.hpp"

namespace starcal::ground {

struct GroundSite {
  double latitude_deg = 0.0, longitude_deg = 0.0, height_m = 0.0;  ///< geodetic (WGS84), east longitude
  double pressure_hpa = 1013.25;
  double air_temperature_c = 10.0;
  double relative_humidity = 0.5;
  double wavelength_um = 0.55;
};

struct PlaceOptions {
  double catalog_epoch_jyear = 2000.0;
  std::optional<GroundSite> site;  ///< refraction and the Earth's motion by eraAtco13
};

struct PlaceCorrections {
  bool proper_motion = false;
  bool aberration = false;
  bool refraction = false;
};

/// Unit direction of every row (ICRS-aligned, or CIO-based observed with a
/// site: a rotation of ICRS that each frame's attitude absorbs). Throws
/// std::runtime_error("FILE:LINE: reason") when a row lacks what the options
/// need (a time for proper motion or refraction) or ERFA refuses it.
std::vector<Eigen::Vector3d> apparent_directions(const StarObservations& obs, const PlaceOptions& opt,
                                                 PlaceCorrections& done);

/// eraAb for a natural direction p (unit), observer velocity v (km/s) and
/// distance to the Sun (au): the proper direction.
Eigen::Vector3d aberrated_direction(const Eigen::Vector3d& p, const Eigen::Vector3d& v_km_s, double sun_distance_au);

}  // namespace starcal::ground
