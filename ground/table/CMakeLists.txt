# The packed coefficient table: writing a CalibrationModel in the flight
# format (and checking it with the flight decoder), reading one back for reports.
starcal_ground_library(table
  SOURCES
    report_trace.cpp
    table_report.cpp
    table_vectors.cpp
    table_writer.cpp
  DEPS starcal_ground_models starcal_ground_core starcal_ground_io starcal::flight nlohmann_json::nlohmann_json)
# The version a report records and `starcal --version` prints, given to the
# one file that defines it (the others need not recompile when it changes).
set_source_files_properties(report_trace.cpp PROPERTIES COMPILE_DEFINITIONS "STARCAL_VERSION=\"${PROJECT_VERSION}\"")
