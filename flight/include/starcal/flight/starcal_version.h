/* The starcal library version, for C and C++ (housekeeping telemetry,
 * compatibility checks in a firmware build). It is the project version of
 * the top-level CMakeLists.txt; the ctest version.matches_project fails when
 * the two disagree, so a release changes both. */
#ifndef STARCAL_FLIGHT_STARCAL_VERSION_H
#define STARCAL_FLIGHT_STARCAL_VERSION_H

#define STARCAL_VERSION_MAJOR 0
#define STARCAL_VERSION_MINOR 1
#define STARCAL_VERSION_PATCH 0
#define STARCAL_VERSION_STRING "0.1.0"
/* One number for comparisons: MAJOR * 10000 + MINOR * 100 + PATCH. */
#define STARCAL_VERSION_NUMBER (STARCAL_VERSION_MAJOR * 10000 + STARCAL_VERSION_MINOR * 100 + STARCAL_VERSION_PATCH)

#endif /* STARCAL_FLIGHT_STARCAL_VERSION_H */
