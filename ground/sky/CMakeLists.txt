# The simulated night-sky test: a catalogue, attitude solutions, the trend of
# the attitude errors, the whole pipeline (simulate, fit, pack, run the flight
# runtime) and its plots.
starcal_ground_library(sky
  SOURCES
    sky_attitude.cpp
    sky_catalog.cpp
    sky_pipeline.cpp
    sky_plots.cpp
    sky_session.cpp
    sky_trend.cpp
    sky_weights.cpp
  DEPS starcal_ground_fit starcal_ground_sim starcal_ground_table starcal_ground_models
       starcal_ground_core starcal_ground_io starcal::flight Eigen3::Eigen nlohmann_json::nlohmann_json)
