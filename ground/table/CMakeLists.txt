# The packed coefficient table: writing a CalibrationModel in the flight
# format (and checking it with the flight decoder), reading one back for reports.
starcal_ground_library(table
  SOURCES
    table_report.cpp
    table_writer.cpp
  DEPS starcal_ground_models starcal_ground_core starcal::flight)
