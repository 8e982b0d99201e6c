# Recalibration from identified stars: reading the stars, their apparent
# places (ERFA), the fit of a change of optics on top of a table, and the
# recalibrated table.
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
       Eigen3::Eigen nlohmann_json::nlohmann_json starcal_erfa)
