# The calibration's data and geometry: the fitted model types, the campaign
# (frames grouped into lattice nodes), the pinhole and alignment geometry, the
# interior orientation fit, the residual field, the distortion-model interface.
starcal_ground_library(core
  SOURCES
    campaign.cpp
    geometry.cpp
    interior_orientation.cpp
    residual_field.cpp
    scurve_scan.cpp
    thermal_plateaus.cpp
  DEPS starcal_ground_io starcal::common Eigen3::Eigen)
