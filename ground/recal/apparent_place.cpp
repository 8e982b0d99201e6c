// Apparent places through ERFA (apparent_place.hpp).
#include "starcal/ground/recal/apparent_place.hpp"

#include <erfa.h>
#include <erfam.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "starcal/ground/io/input_error.hpp"

namespace starcal::ground {

namespace {

constexpr double kSpeedOfLightKmS = 299792.458;
constexpr double kMasToRad = ERFA_DAS2R / 1000.0;
/// The observer's distance to the Sun in eraAb's small gravitational term:
/// 1 au for the Earth and a spacecraft near it.
constexpr double kObserverSunDistanceAu = 1.0;

Eigen::Vector3d direction(double ra_rad, double dec_rad) {
  double p[3];
  eraS2c(ra_rad, dec_rad, p);
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

/// The catalogue place moved to the row's epoch (radians).
void moved_place(const StarRow& s, const PlaceOptions& opt, const std::string& file, double& ra, double& dec) {
  ra = s.ra_deg * ERFA_DD2R;
  dec = s.dec_deg * ERFA_DD2R;
  if (s.pmra_mas_yr == 0.0 && s.pmdec_mas_yr == 0.0) return;
  if (!s.has_time) fail_at(file, s.line, "proper motion needs the epoch of observation (time_utc or epoch_jyear)");
  const double cosd = std::cos(dec);
  if (cosd < 1e-9) fail_at(file, s.line, "proper motion at a celestial pole is not defined in right ascension");
  double e1a = 0.0, e1b = 0.0;
  julian_epoch_to_jd(opt.catalog_epoch_jyear, e1a, e1b);
  double ra2 = 0.0, dec2 = 0.0, pmr2 = 0.0, pmd2 = 0.0, px2 = 0.0, rv2 = 0.0;
  // pmra_mas_yr is μα·cos δ; eraPmsafe takes dα/dt. No parallax, no radial
  // velocity: negligible for a tracker's stars.
  const int j = eraPmsafe(ra, dec, s.pmra_mas_yr * kMasToRad / cosd, s.pmdec_mas_yr * kMasToRad, 0.0, 0.0, e1a, e1b,
                          s.utc_jd1, s.utc_jd2, &ra2, &dec2, &pmr2, &pmd2, &px2, &rv2);
  if (j < 0 || j > 1) fail_at(file, s.line, "ERFA eraPmsafe refused the proper motion (status " + std::to_string(j) + ")");
  ra = ra2;
  dec = dec2;
}

Eigen::Vector3d observed_direction(const StarRow& s, const GroundSite& g, double ra, double dec, const std::string& file) {
  if (!s.has_utc) fail_at(file, s.line, "refraction (--site) needs each row's time_utc");
  double aob = 0, zob = 0, hob = 0, dob = 0, rob = 0, eo = 0;
  const int j = eraAtco13(ra, dec, 0.0, 0.0, 0.0, 0.0, s.utc_jd1, s.utc_jd2, 0.0, g.longitude_deg * ERFA_DD2R,
                          g.latitude_deg * ERFA_DD2R, g.height_m, 0.0, 0.0, g.pressure_hpa, g.air_temperature_c,
                          g.relative_humidity, g.wavelength_um, &aob, &zob, &hob, &dob, &rob, &eo);
  if (j != 0 && j != 1) fail_at(file, s.line, "ERFA eraAtco13 refused the time (status " + std::to_string(j) + ")");
  if (zob > ERFA_DPI / 2.0) fail_at(file, s.line, "the star is below the horizon at that time and site");
  return direction(rob, dob);
}

}  // namespace

Eigen::Vector3d aberrated_direction(const Eigen::Vector3d& p, const Eigen::Vector3d& v_km_s, double sun_distance_au) {
  double pnat[3] = {p.x(), p.y(), p.z()};
  double v[3] = {v_km_s.x() / kSpeedOfLightKmS, v_km_s.y() / kSpeedOfLightKmS, v_km_s.z() / kSpeedOfLightKmS};
  const double bm1 = std::sqrt(1.0 - (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  double ppr[3];
  eraAb(pnat, v, sun_distance_au, bm1, ppr);
  return Eigen::Vector3d(ppr[0], ppr[1], ppr[2]).normalized();
}

std::vector<Eigen::Vector3d> apparent_directions(const StarObservations& obs, const PlaceOptions& opt,
                                                 PlaceCorrections& done) {
  done = {};
  if (opt.site && obs.has_velocity) {
    fail_at(obs.files.front(), 0, "--site computes the Earth's motion itself: give --site or the velocity columns, not both");
  }
  std::vector<Eigen::Vector3d> out;
  out.reserve(obs.rows.size());
  for (const StarRow& s : obs.rows) {
    const std::string& file = obs.files[s.file];
    double ra = 0.0, dec = 0.0;
    moved_place(s, opt, file, ra, dec);
    if (opt.site) {
      out.push_back(observed_direction(s, *opt.site, ra, dec, file));
    } else if (obs.has_velocity) {
      out.push_back(aberrated_direction(direction(ra, dec), s.velocity_km_s, kObserverSunDistanceAu));
    } else {
      out.push_back(direction(ra, dec));
    }
  }
  done.proper_motion = obs.has_proper_motion;
  done.aberration = obs.has_velocity || opt.site.has_value();
  done.refraction = opt.site.has_value();
  return out;
}

}  // namespace starcal::ground
