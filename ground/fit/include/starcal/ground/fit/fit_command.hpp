// `starcal fit` as a library call (also used by `demo`): read, fit, pack,
// then write table, plots and report — everything computed before anything
// is written, and every output staged completely beside its target before
// the first is renamed into place (StagedOutputs), so that a failure leaves
// earlier files as they were.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <optional>

#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/fit/scurve_fit.hpp"
#include "starcal/ground/fit/star_sigma.hpp"
#include "starcal/ground/fit/thermal_fit.hpp"
#include "starcal/ground/io/atomic_file.hpp"

namespace starcal::ground {

struct FitCommandOptions {
  std::filesystem::path campaign;  ///< one campaign file (used when `campaigns` is empty)
  /// Campaign files: their rows are grouped into temperature plateaus
  /// (core/thermal_plateaus.hpp); two or more plateaus fit the temperature
  /// model (fit/thermal_fit.hpp) and need a validation set with temperatures.
  std::vector<std::filesystem::path> campaigns;
  std::filesystem::path validation;  ///< empty: leave-one-node-out cross-validation
  std::filesystem::path table;
  std::filesystem::path report;  ///< empty: no report (and no plots unless `plots` is set)
  std::filesystem::path plots;  ///< empty: "<report without .json>-plots"
  std::string scalar = "f64";   ///< f64 | f32 | fixed
  std::filesystem::path export_opencv;  ///< non-empty: also write the OpenCV camera file (opencv_camera.hpp)
  /// Its model (5, 8, 12 or 14 coefficients); 0: every one is fitted and the
  /// file holds the one choose_opencv_model() picks (opencv_choice.hpp).
  int opencv_model = 0;
  std::vector<std::string> command_line;  ///< recorded in the report
  /// Sub-pixel scan: when given, the S-curve is fitted from it and removed
  /// from every centroid first; the table is then zone + S-curve.
  std::filesystem::path scurve_scan;
  FitOptions fit;
  CampaignOptions campaign_options;
  /// How every turntable CSV (campaigns, validation, scan) names its
  /// columns and writes its angles (--columns, --angle-unit).
  TurntableFormat format;
  double plateau_width_c = kPlateauSpreadC;  ///< largest spread of one temperature plateau
  /// Also write the star weights (star_sigma.hpp) as the table's
  /// star-weight block: needs a validation set, one temperature plateau.
  bool star_sigma = false;
  /// Inputs that are not yet at their path: input path -> the file holding
  /// its bytes (`demo` fits the files it has staged but not yet committed).
  /// The report and the summary name the input's own path.
  std::map<std::filesystem::path, std::filesystem::path> read_from;
};

struct FitCommandResult {
  CalibrationFit fit;  ///< the paper's method (uncorrected centroids)
  std::optional<ScurveCompensation> scurve;  ///< with --scurve-scan: what the table holds
  /// Two or more temperature plateaus: the temperature model (the table);
  /// `fit` is then the reference plateau's own fit (its reference_fit, moved).
  std::optional<ThermalFit> thermal;
  nlohmann::json report;
  std::string summary;
  /// With --scurve-scan, when the S-curve did not lower the held-out figure
  /// (scurve_rejection): what the report records as scurve_rejected; the
  /// table is then the paper's, `scurve` empty. Null otherwise.
  nlohmann::json scurve_rejected;
  std::vector<std::string> warnings;  ///< printed on stderr by the command
  /// With --scurve-scan: the scan positions with fewer frames than the most
  /// of their site ({line, frames, site_frames}; the report's scan_short_positions).
  nlohmann::json scan_short_positions = nlohmann::json::array();
  std::vector<std::filesystem::path> written;
  std::optional<StarSigmaEstimate> star_sigma;  ///< with FitCommandOptions::star_sigma
};

/// The default plot folder for a report path.
std::filesystem::path default_plots_dir(const std::filesystem::path& report);

/// Everything `fit` writes, computed and checked but not written.
struct FitOutputFiles {
  std::vector<FileRole> inputs;   ///< what no output may be
  std::vector<FileRole> outputs;  ///< table, report, OpenCV file, every plot
  /// Path and bytes of each output, in staging order (table, plots, OpenCV file, report).
  std::vector<std::pair<std::filesystem::path, std::string>> staged;
  std::filesystem::path plots_dir;  ///< empty: no plots
};

/// Reads, fits, packs and renders; writes nothing (the seam `demo` uses to
/// put a fit's outputs into its own output set).
FitCommandResult prepare_fit_command(const FitCommandOptions& options, FitOutputFiles& files);

/// Stages `files` into `set` (declared with files.inputs and files.outputs),
/// creating the plot folder when it is new (appended to `created_folders`,
/// for the caller to remove should the set not be committed).
void stage_fit_outputs(const FitOutputFiles& files, StagedOutputs& set,
                       std::vector<std::filesystem::path>& created_folders);

/// prepare_fit_command, then every output staged and committed as one set.
FitCommandResult run_fit_command(const FitCommandOptions& options);

}  // namespace starcal::ground
