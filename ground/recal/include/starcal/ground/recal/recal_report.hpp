// The report (JSON, keys in docs/conventions.md) and plots of a
// recalibration.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "starcal/ground/recal/recalibrate.hpp"
#include "starcal/ground/table/report_trace.hpp"

namespace starcal::ground {

struct RecalReportContext {
  std::vector<std::string> command_line;
  std::vector<InputFileFacts> inputs;  ///< observations, then the base table
  std::string base_table_path;         ///< empty with a nominal start
  std::string table_path;              ///< the new table
  std::string plots_dir;               ///< empty: no plots
};

nlohmann::json recalibration_report(const RecalibrationResult& r, const RecalReportContext& ctx);

/// (file name, content): recal-residual-field.svg/.csv, recal-residual-radius.svg/.csv.
std::vector<std::pair<std::string, std::string>> recalibration_plots(const RecalibrationResult& r);

/// The lines the command prints.
std::string recalibration_summary(const RecalibrationResult& r);

}  // namespace starcal::ground
