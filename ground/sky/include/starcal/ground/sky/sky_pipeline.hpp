// The whole sky test of the paper's §2.2 in one call, as `starcal sky` runs it:
// simulate a turntable campaign and a validation set of the sensor, fit it
// (fit_calibration: every registered model), then fly the sky test with each
// model — the table models (polynomial, zone) THROUGH THE FLIGHT RUNTIME
// (pack_table → TableStore → correct_star, in the chosen scalar), the others
// (radial, neural_net: not tables) with their ground correction — and compare
// the simulated low-frequency attitude error with the calibration's estimate.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "starcal/common/table_layout.hpp"
#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/sim/simulator.hpp"
#include "starcal/ground/sky/sky_session.hpp"

namespace starcal::ground {

struct SkyPipelineOptions {
  std::string preset = "paper";    ///< simulator preset of the sensor (truth)
  std::uint64_t campaign_seed = 1; ///< seed of the simulated calibration campaign
  int validation_points = 200;
  common::ScalarKind scalar = common::ScalarKind::kF64;  ///< flight runtime scalar for the table models
  SkyTestOptions sky;
};

struct SkyMethodSummary {
  std::string name;
  std::string applied_by;  ///< "flight runtime (f64)" or "ground correction"
  double validation_x_3sigma_arcsec = 0.0, validation_y_3sigma_arcsec = 0.0;
  double validation_x_max_arcsec = 0.0, validation_y_max_arcsec = 0.0;  ///< largest |error| there
  double estimated_lsfe_x_arcsec = 0.0, estimated_lsfe_y_arcsec = 0.0;  ///< validation 3σ / √N
  double simulated_lsfe_x_arcsec = 0.0, simulated_lsfe_y_arcsec = 0.0;  ///< 3σ of the trend
  double ratio_x = 0.0, ratio_y = 0.0;  ///< simulated / estimated
  double total_x_3sigma_arcsec = 0.0, total_y_3sigma_arcsec = 0.0;
  double total_x_max_arcsec = 0.0, total_y_max_arcsec = 0.0;  ///< largest |attitude error − offset|
  long stars_dropped = 0;
  /// Error budget of the validation figure (same points, same model), from
  /// the simulator's truth: the centroids re-projected without noise
  /// ("no_noise": S-curve kept) and without noise and S-curve ("frozen": what
  /// is left is the model's own error field, including the noise and S-curve
  /// frozen into it at the calibration nodes). frozen / validation is what
  /// the ratio simulated/estimated would be if a moving star averaged its own
  /// noise and S-curve away completely and the model error averaged as 1/√N.
  double no_noise_x_3sigma_arcsec = 0.0, no_noise_y_3sigma_arcsec = 0.0;
  double frozen_x_3sigma_arcsec = 0.0, frozen_y_3sigma_arcsec = 0.0;
};

struct SkyPipelineResult {
  SkyPipelineOptions options;
  SimulatedCampaign sim;
  CalibrationFit fit;
  SkyTestResult sky;
  std::vector<SkyMethodSummary> methods;  ///< fit.methods order
  /// The packed tables the sky test loaded, file name (sky_zone.bin,
  /// sky_polynomial.bin) → bytes; written by the caller with its other
  /// outputs as one set (never during the run, so that a table never lands
  /// on a later output of the same run).
  std::map<std::string, std::vector<std::uint8_t>> tables;
  double seconds_simulate_fit = 0.0;
  double seconds_sky = 0.0;
  const SkyMethodSummary* method(std::string_view name) const;
};

SkyPipelineResult run_sky_pipeline(const SkyPipelineOptions& options);

/// The sky report (methods.<name>.{estimated,simulated}_lsfe_{x,y}_arcsec, …).
nlohmann::json sky_report_json(const SkyPipelineResult& r);

/// The sky pictures, file name → text (each SVG with a CSV of its data
/// beside it, same name): sky-trails.svg (Fig. 5: every
/// star trail over the detector, with the calibration nodes),
/// sky-attitude-x.svg / -y.svg (Fig. 6: the zone model's attitude error per
/// axis with its trend), sky-trends-x.svg / -y.svg (every model's trend).
std::map<std::string, std::string> sky_plots(const SkyPipelineResult& r);

/// Writes sky_plots() into dir (created if needed); returns the files written.
std::vector<std::filesystem::path> write_sky_plots(const SkyPipelineResult& r, const std::filesystem::path& dir);

}  // namespace starcal::ground
