// What `fit` writes besides the table: the report JSON (the documented keys plus the
// fit's diagnostics), the human summary, and the SVG plots.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/table/report_trace.hpp"

namespace starcal::ground {

/// Names of the inputs/outputs, recorded in the report.
struct ReportContext {
  std::string campaign_path;
  std::string validation_path;  ///< empty: cross-validation
  std::string table_path;
  std::string scalar = "f64";
  std::size_t table_bytes = 0;
  std::string plots_dir;
  std::vector<std::string> command_line;    ///< argv as given (recorded as is)
  std::vector<InputFileFacts> inputs;       ///< one per input file, in the order read
  std::span<const std::uint8_t> table_data;  ///< the packed table (for its CRC); empty: facts from the fields above
  std::string created_utc;                  ///< empty: now
  std::string opencv_path;                  ///< the OpenCV camera file written, if any
};

/// One figure set as the report writes it everywhere (x/y 3 sigma, points,
/// means; null 3 sigma with a note below 10 points).
nlohmann::json figures_json(const AxisFigures& f);

/// methods.METHOD.validation: the figures with the kind ("validation_set",
/// "cross_validation") and, for cross-validation, the scheme. One writer for
/// `fit` and `evaluate`.
nlohmann::json method_validation_json(const AxisFigures& figures, const std::string& kind, int folds = 0);
/// The report's `validation` section (kind, points, extrapolated_points,
/// source or, for cross-validation, the note). One writer for `fit` and `evaluate`.
nlohmann::json validation_section_json(const std::string& kind, std::size_t points, std::size_t extrapolated,
                                       const std::string& source);

nlohmann::json fit_report_json(const CalibrationFit& fit, const ReportContext& ctx);

/// The geometry of the table that was written, when it is not the paper's
/// core fit of `fit_report_json` (a sub-pixel scan, a temperature model).
struct TableGeometry {
  std::string method;                          ///< the table's entry of `methods`
  const CalibrationModel* model = nullptr;     ///< null: the core fit's own geometry
  const InteriorOrientationFit* core = nullptr;  ///< the core fit whose alignment the table holds
  std::string pre_correction_note;             ///< what the pre-correction fit is
};
/// Records table.method; with a model, the report's intrinsics,
/// alignment_rad, standard_errors, correlation and principal_point become
/// the table's (the covariance that of `core`), and the core fit of the
/// report goes to pre_correction_fit.
void add_table_geometry(nlohmann::json& report, const TableGeometry& table);
/// One summary line with the table's geometry (empty for the core fit's own).
std::string table_geometry_text(const TableGeometry& table);

/// A short human summary (stdout of `fit`).
std::string fit_summary_text(const CalibrationFit& fit);

/// file name → file text: "<method>-residuals.svg" per model,
/// "boundary-jump.svg", "distortion.svg" (the residual field before any
/// correction), and beside each SVG a CSV of the same name with its data.
std::map<std::string, std::string> fit_plots(const CalibrationFit& fit);

}  // namespace starcal::ground
