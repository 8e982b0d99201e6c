# The distortion models fitted to the residual field: radial, global
# polynomial, net zone division, neural network.
starcal_ground_library(models
  SOURCES
    neural_net.cpp
    polynomial_model.cpp
    radial_model.cpp
    standard_models.cpp
    zone_model.cpp
  DEPS starcal_ground_core Eigen3::Eigen)
