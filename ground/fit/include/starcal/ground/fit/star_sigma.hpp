// Per-star weights for attitude determination: the 1σ error of a corrected
// star direction per mesh cell and sensor axis (ΔLx, ΔLy of the paper's
// eqs. 11-12), written into the table as its star-weight block
// (common/table_sigma_block.hpp) and returned with each star by the flight
// runtime. A wide-field tracker's error depends on where the star is in the
// field, so the weight 1/σ² of QUEST / ESOQ / the SVD method should too.
//
// What a star in flight is wrong by, per axis, is the sum of two parts:
//   model   the written table's own error at points it was not fitted on:
//           the residuals of the table (decoded and run by the flight
//           runtime, f64) on the held-out validation points, as mean
//           squares about zero (a bias counts);
//   frame   one frame's centroid noise: the frame-to-frame scatter of the
//           campaign's repeated rows about their node's mean, each row
//           counted in the cell its centroid falls in, scaled by
//           n/(n - 1) for the node mean it is taken from, and turned into
//           direction error through the pinhole's derivative at the cell's
//           centre.
// σ² = model + frame, per cell and axis. A cell with few samples is pooled
// toward the whole field's figure: each part's mean square is
// (Σ samples + k·global) / (n + k) with k = kStarSigmaPriorSamples, so an
// empty cell gets the global figure and a well-sampled one its own. The
// validation points are themselves means of frames, so their residuals hold
// a little noise as well: σ errs on the large side by that share.
// Node residuals are never used: the zone model passes through the nodes.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/io/turntable_rows.hpp"

namespace starcal::ground {

/// Pseudo-samples of the global figure each cell's mean square starts from.
inline constexpr double kStarSigmaPriorSamples = 5.0;

struct StarSigmaCell {
  double sigma_x_arcsec = 0.0, sigma_y_arcsec = 0.0;
  int validation_points = 0;  ///< held-out points in the cell
  int frame_samples = 0;      ///< campaign frames in the cell
};

struct StarSigmaEstimate {
  int nx = 0, ny = 0;              ///< mesh nodes per axis; cells (nx-1)·(ny-1), index j·(nx-1)+i
  std::vector<StarSigmaCell> cells;
  std::size_t validation_points = 0, frame_samples = 0;
  double model_rms_x_arcsec = 0.0, model_rms_y_arcsec = 0.0;  ///< whole field, held-out
  double frame_rms_x_arcsec = 0.0, frame_rms_y_arcsec = 0.0;  ///< whole field, one frame
  double sigma_x_arcsec = 0.0, sigma_y_arcsec = 0.0;          ///< whole field, the two together
};

/// The estimate for the packed table `table` (whose model is `model`, its
/// alignment the reference of the residuals), from the campaign (its nodes
/// and its rows) and the held-out points. Throws std::runtime_error naming
/// `validation_source` when there is no held-out point.
StarSigmaEstimate estimate_star_sigma(const CalibrationModel& model, std::span<const std::uint8_t> table,
                                      const Campaign& campaign, std::span<const TurntableRow> campaign_rows,
                                      std::span<const TurntablePoint> validation, const std::string& validation_source);

/// Appends the star-weight block of e to the packed table (throws naming
/// `table_name` when the encoder refuses it: a σ of 256″ or more).
void append_star_sigma(std::vector<std::uint8_t>& table, const StarSigmaEstimate& e, const std::string& table_name);

/// The report's star_sigma object (docs/conventions.md).
nlohmann::json star_sigma_json(const StarSigmaEstimate& e);

}  // namespace starcal::ground
