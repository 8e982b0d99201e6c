# A whole calibration: interior orientation, every model, held-out accuracy,
# boundary jump, the report (JSON, text, plots) and the `fit` outputs.
starcal_ground_library(fit
  SOURCES
    calibration_fit.cpp
    evaluation.cpp
    fit_command.cpp
    fit_plots.cpp
    opencv_choice.cpp
    fit_report.cpp
    scurve_fit.cpp
    scurve_report.cpp
    star_sigma.cpp
    table_diff.cpp
    table_scoring.cpp
    thermal_fit.cpp
    thermal_report.cpp
  DEPS starcal_ground_table starcal_ground_models starcal_ground_core starcal_ground_io starcal::flight
       Eigen3::Eigen nlohmann_json::nlohmann_json)
