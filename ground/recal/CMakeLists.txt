# Recalibration from identified stars: reading the stars, their apparent
# places (ERFA), the fit of a change of optics on top of a table, and the
# recalibrated table.
find_library(ERFA_LIBRARY NAMES erfa REQUIRED)
find_path(ERFA_INCLUDE_DIR erfa.h REQUIRED)
starcal_ground_library(recal
  SOURCES
    apparent_place.cpp
    recal_fit.cpp
    recal_plots.cpp
    recal_report.cpp
    recal_table.cpp
    recalibrate.cpp
    star_observations.cpp
  DEPS starcal_ground_sky starcal_ground_table starcal_ground_core starcal_ground_io starcal::flight
       Eigen3::Eigen nlohmann_json::nlohmann_json ${ERFA_LIBRARY})
target_include_directories(starcal_ground_recal SYSTEM PRIVATE ${ERFA_INCLUDE_DIR})
