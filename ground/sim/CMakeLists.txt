# The simulated star tracker on a turntable: campaigns, validation sets and
# their truth, for `starcal simulate`, `demo`, the sky test and the tests.
starcal_ground_library(sim
  SOURCES
    simulator.cpp
  DEPS starcal_ground_core starcal_ground_io Eigen3::Eigen nlohmann_json::nlohmann_json)
