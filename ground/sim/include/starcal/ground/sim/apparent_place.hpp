// Where a listed star appears to an observer in orbit, computed with ERFA
// (the IAU SOFA routines in C): the star's place moved by its proper motion
// to the time of the frame and seen from the observer's barycentric position
// (eraPmpx), then the relativistic aberration of the observer's barycentric
// velocity (eraAb). Times go through ERFA's UTC, TAI and TT scales, and the
// Earth's barycentric position and velocity come from eraEpv00. Light
// deflection by the Sun is left out: away from the Sun it changes the
// angles inside a 20° field by far less than a thousandth of a pixel.
#pragma once

#include <string>

#include <Eigen/Core>

#include "starcal/ground/sim/star_list.hpp"

namespace starcal::ground {

/// A moment as ERFA takes it: a two-part Julian date in UTC (ERFA's
/// quasi-JD, whose days are of 86 400 or 86 401 SI seconds) and the same
/// moment in TT; TDB is taken equal to TT (they differ by < 2 ms).
struct FrameTime {
  double utc1 = 0.0, utc2 = 0.0;
  double tt1 = 0.0, tt2 = 0.0;
};

/// The moment `seconds` after 0 h UTC of the given date; throws
/// std::invalid_argument for a date ERFA refuses.
FrameTime utc_time(int year, int month, int day, double seconds);

/// The moment as ISO 8601 UTC with milliseconds, "2027-03-20T12:00:00.000Z".
std::string iso8601_utc(const FrameTime& t);

/// Julian epoch (TT) of the moment, e.g. 2027.2137.
double julian_epoch(const FrameTime& t);

/// The Earth's barycentric (BCRS) position, au, and velocity, km/s, and its
/// heliocentric position, au (eraEpv00).
struct EarthState {
  Eigen::Vector3d barycentric_position_au = Eigen::Vector3d::Zero();
  Eigen::Vector3d barycentric_velocity_km_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d heliocentric_position_au = Eigen::Vector3d::Zero();
};
EarthState earth_state(const FrameTime& t);

/// The observer: barycentric position (au) and velocity (km/s), and its
/// distance from the Sun (au).
struct Observer {
  Eigen::Vector3d barycentric_position_au = Eigen::Vector3d::Zero();
  Eigen::Vector3d barycentric_velocity_km_s = Eigen::Vector3d::Zero();
  double sun_distance_au = 1.0;
};

/// The star's catalogue direction (ICRS, unit vector) at the list's epoch.
Eigen::Vector3d catalogue_direction(const ListedStar& star);

/// The unit vector (ICRS axes) in which the observer sees the star at
/// `epoch_jyear` (TT): eraPmpx from the list's epoch (no parallax, no radial
/// velocity: the list has neither), then eraAb for the observer's velocity.
Eigen::Vector3d apparent_direction(const ListedStar& star, double list_epoch_jyear, double epoch_jyear,
                                   const Observer& observer);

/// The speed of light, km/s, and the astronomical unit, km (ERFA's constants).
double speed_of_light_km_s();
double kilometres_per_au();

}  // namespace starcal::ground
