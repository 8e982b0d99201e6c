// `starcal evaluate`: an existing table scored on new turntable points, with
// the figures and report keys of the fit report's validation section (the
// same writers: method_validation_json, validation_section_json).
//
// The table holds no turntable-to-sensor alignment (docs/table-format.md):
// it is taken from the table's fit report when one is given (its
// alignment_rad; the report must record this table's size and CRC-32), so
// that the figures are those the fit reported for the same points; without
// one it is solved as the best rotation of the validation points' turntable
// directions onto the table's star vectors, and the report says so.
#pragma once

#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/core/thermal_plateaus.hpp"
#include "starcal/ground/fit/evaluation.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/io/turntable_rows.hpp"

namespace starcal::ground {

struct EvaluateOptions {
  std::filesystem::path table;
  std::filesystem::path validation;
  std::filesystem::path fit_report;  ///< empty: the alignment is solved on the validation points
  std::filesystem::path report;      ///< empty: no report
  std::filesystem::path plots;       ///< empty: no plots
  TurntableFormat format;
  CampaignOptions campaign_options;
  double plateau_width_c = kPlateauSpreadC;
  std::vector<std::string> command_line;
};

struct EvaluateResult {
  std::string method;  ///< zone, zone_scurve or zone_thermal (from the table's blocks)
  AxisFigures figures;
  std::size_t extrapolated = 0;
  Alignment alignment;
  bool alignment_solved = false;  ///< true: the best rotation on the validation points
  nlohmann::json report;
  std::string summary;
  std::vector<std::filesystem::path> written;
};

/// Reads, scores and writes the report (all or nothing); throws
/// std::runtime_error ("FILE[:LINE]: reason") on bad input, nothing written.
EvaluateResult run_evaluate_command(const EvaluateOptions& options);

/// Writes `report_text` (when `report` is named) and the plot files (when
/// `plots` is named: the folder is checked, created when new and removed
/// again on failure) as one output set; returns what was written.
std::vector<std::filesystem::path> write_report_and_plots(std::span<const FileRole> inputs,
                                                          const std::filesystem::path& report,
                                                          const std::string& report_text,
                                                          const std::filesystem::path& plots,
                                                          const std::map<std::string, std::string>& plot_files);

/// φ1, φ2, φ3 of a rotation A = Rz(φ3)·Ry(φ2)·Rx(φ1) (the paper's eq. 1).
Alignment alignment_of(const Eigen::Matrix3d& a);

}  // namespace starcal::ground
