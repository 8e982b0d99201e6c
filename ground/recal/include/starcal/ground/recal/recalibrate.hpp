// `starcal recalibrate` without the command line: read the identified stars,
// form their apparent places, turn the centroids into vectors with the base
// table (or the nominal pinhole), screen, fit the change of optics, score it
// on held-out frames, and build the new table. The report and plots are
// recal_report.hpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "starcal/ground/recal/apparent_place.hpp"
#include "starcal/ground/recal/recal_fit.hpp"
#include "starcal/ground/recal/star_observations.hpp"

namespace starcal::ground {

struct RecalibrateOptions {
  std::vector<std::filesystem::path> observations;
  std::optional<std::filesystem::path> table;  ///< the base table; else the nominal pinhole below
  double focal_px = 0.0;
  int detector_width = 0, detector_height = 0;  ///< 0: the table's
  std::optional<std::pair<double, double>> principal_point;  ///< default: the detector centre
  FreeParameters free;
  PlaceOptions place;
  /// Other frames to score the base and the new optics on (never fitted).
  std::vector<std::filesystem::path> score;
};

/// The base and the new optics on the frames of separate files.
struct SeparateScore {
  std::size_t frames_used = 0, frames_skipped = 0, rejected = 0;
  HoldoutFigures before, after;
};

inline constexpr std::size_t kMinFrames = 3;
inline constexpr std::size_t kMinStars = 30;

struct RecalibrationResult {
  StarObservations observations;
  PlaceCorrections place;
  RecalStars stars;
  std::vector<StarFrame> frames_read;
  Screening screening;
  OpticsFit fit;
  Holdout holdout;
  bool from_table = false;
  std::vector<std::uint8_t> base_table;  ///< the table read, or the nominal one
  std::vector<std::uint8_t> new_table;
  double base_f = 0.0, base_x0 = 0.0, base_y0 = 0.0;  ///< the base table's stored optics
  int detector_width = 0, detector_height = 0;
  std::vector<std::string> warnings;                  ///< also printed by the command
  std::optional<SeparateScore> separate;              ///< with RecalibrateOptions::score
};

/// Throws std::runtime_error with the file, line and reason on bad input, and
/// when the data cannot support a recalibration (fewer than 3 usable frames
/// or 30 stars).
RecalibrationResult recalibrate(const RecalibrateOptions& o);

}  // namespace starcal::ground
