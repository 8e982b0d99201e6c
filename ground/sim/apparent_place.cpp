// Apparent places with ERFA (see apparent_place.hpp).
#include "starcal/ground/sim/apparent_place.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <erfa.h>
#include <erfam.h>

namespace starcal::ground {

namespace {
constexpr double kSecondsPerDay = 86400.0;
constexpr double kKmPerAu = ERFA_DAU / 1000.0;
constexpr double kMasToRad = ERFA_DAS2R / 1000.0;
}  // namespace

double speed_of_light_km_s() { return ERFA_CMPS / 1000.0; }
double kilometres_per_au() { return kKmPerAu; }

FrameTime utc_time(int year, int month, int day, double seconds) {
  FrameTime t;
  if (eraDtf2d("UTC", year, month, day, 0, 0, 0.0, &t.utc1, &t.utc2) < 0) {
    throw std::invalid_argument("simulate: " + std::to_string(year) + "-" + std::to_string(month) + "-" +
                                std::to_string(day) + " is not a date");
  }
  t.utc2 += seconds / kSecondsPerDay;
  double tai1 = 0.0, tai2 = 0.0;
  if (eraUtctai(t.utc1, t.utc2, &tai1, &tai2) < 0 || eraTaitt(tai1, tai2, &t.tt1, &t.tt2) != 0) {
    throw std::invalid_argument("simulate: ERFA cannot convert the date to TT");
  }
  return t;
}

std::string iso8601_utc(const FrameTime& t) {
  int ymd[3] = {0, 0, 0}, hmsf[4] = {0, 0, 0, 0};
  if (eraD2dtf("UTC", 3, t.utc1, t.utc2, &ymd[0], &ymd[1], &ymd[2], hmsf) < 0) {
    throw std::invalid_argument("simulate: ERFA cannot format the date");
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", ymd[0], ymd[1], ymd[2], hmsf[0], hmsf[1],
                hmsf[2], hmsf[3]);
  return buf;
}

double julian_epoch(const FrameTime& t) { return eraEpj(t.tt1, t.tt2); }

EarthState earth_state(const FrameTime& t) {
  double pvh[2][3], pvb[2][3];
  // Status 1 means a date outside 1900-2100, where the series degrades; the
  // simulator's dates are well inside.
  (void)eraEpv00(t.tt1, t.tt2, pvh, pvb);
  EarthState e;
  for (int k = 0; k < 3; ++k) {
    e.barycentric_position_au[k] = pvb[0][k];
    e.barycentric_velocity_km_s[k] = pvb[1][k] * kKmPerAu / kSecondsPerDay;
    e.heliocentric_position_au[k] = pvh[0][k];
  }
  return e;
}

Eigen::Vector3d catalogue_direction(const ListedStar& star) {
  double p[3];
  eraS2c(star.ra_deg * ERFA_DD2R, star.dec_deg * ERFA_DD2R, p);
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d apparent_direction(const ListedStar& star, double list_epoch_jyear, double epoch_jyear,
                                   const Observer& observer) {
  const double rc = star.ra_deg * ERFA_DD2R, dc = star.dec_deg * ERFA_DD2R;
  // eraPmpx takes dα/dt; the list gives μα·cos δ.
  const double cos_dec = std::cos(dc);
  const double pr = star.pmra_mas_yr == 0.0 ? 0.0 : star.pmra_mas_yr * kMasToRad / cos_dec;
  const double pd = star.pmdec_mas_yr * kMasToRad;
  double pob[3] = {observer.barycentric_position_au.x(), observer.barycentric_position_au.y(),
                   observer.barycentric_position_au.z()};
  double pco[3];
  eraPmpx(rc, dc, pr, pd, 0.0, 0.0, epoch_jyear - list_epoch_jyear, pob, pco);
  const Eigen::Vector3d beta = observer.barycentric_velocity_km_s / speed_of_light_km_s();
  double v[3] = {beta.x(), beta.y(), beta.z()};
  const double bm1 = std::sqrt(1.0 - beta.squaredNorm());
  double ppr[3];
  eraAb(pco, v, observer.sun_distance_au, bm1, ppr);
  return Eigen::Vector3d(ppr[0], ppr[1], ppr[2]).normalized();
}

}  // namespace starcal::ground
