// `starcal diff A.bin B.bin`: how far two tables' star vectors are apart over
// the field, once the rotation common to the whole field is removed (a
// rotation is the alignment's business, not the optics'): a recalibration or
// a re-fit judged at a glance.
//
// The field: a grid of pixel centres over the detector both tables share
// (tables of different detectors are refused), each centroid through either
// table's flight runtime (double); B's vectors rotated by the best rotation
// onto A's (core/geometry.hpp's best_rotation), then the angle errors of the
// paper's eqs. 11-12 (A as the reference): 3σ and max per axis, and the
// angle between the vectors (3·RMS about zero, and max).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "starcal/ground/fit/evaluation.hpp"

namespace starcal::ground {

struct DiffOptions {
  std::filesystem::path a, b;
  std::filesystem::path report;  ///< empty: no report
  std::filesystem::path plots;   ///< empty: no plots
  int grid = 64;                 ///< pixels per detector side (grid x grid centroids)
  double temperature_c = 0.0;    ///< for a table with a temperature model
  bool has_temperature = false;  ///< false: each table's own (reference) optics
  std::vector<std::string> command_line;
};

struct DiffResult {
  std::size_t points = 0;
  AxisFigures axes;                 ///< (ΔLx, ΔLy) after the rotation is removed
  double total_3sigma_arcsec = 0.0;  ///< 3·RMS of the angle between the vectors
  double total_max_arcsec = 0.0;
  Eigen::Vector3d rotation_axis = Eigen::Vector3d::UnitZ();  ///< sensor frame, unit
  double rotation_angle_arcsec = 0.0;  ///< B's vectors are rotated by this onto A's
  nlohmann::json report;
  std::string summary;
  std::vector<std::filesystem::path> written;
};

/// Throws std::runtime_error ("FILE: reason") on bad input; nothing written.
DiffResult run_diff_command(const DiffOptions& options);

}  // namespace starcal::ground
