// What `fit` writes besides the table: the report JSON (SPEC §5 keys plus the
// fit's diagnostics), the human summary, and the SVG plots.
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "starcal/ground/fit/calibration_fit.hpp"

namespace starcal::ground {

/// Names of the inputs/outputs, recorded in the report.
struct ReportContext {
  std::string campaign_path;
  std::string validation_path;  ///< empty: cross-validation
  std::string table_path;
  std::string scalar = "f64";
  std::size_t table_bytes = 0;
  std::string plots_dir;
};

nlohmann::json fit_report_json(const CalibrationFit& fit, const ReportContext& ctx);

/// A short human summary (stdout of `fit`).
std::string fit_summary_text(const CalibrationFit& fit);

/// file name → SVG text: "<method>-residuals.svg" per model, "boundary-jump.svg".
std::map<std::string, std::string> fit_plots(const CalibrationFit& fit);

}  // namespace starcal::ground
