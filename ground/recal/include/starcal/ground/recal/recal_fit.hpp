// Recalibration from identified stars: per-frame attitude (closed form, SVD),
// rejection of misidentified stars, the least-squares fit of the change of
// optics with every frame's attitude re-solved inside the fit, and the
// k-fold hold-out by frame. docs/results.md explains the method.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "starcal/ground/recal/optics_change.hpp"

namespace starcal::ground {

/// Every star of the fit: the base table's view of it and its direction.
struct RecalStars {
  std::vector<BaseStar> base;       ///< per row
  std::vector<Eigen::Vector3d> ref; ///< per row: apparent direction (unit)
};

/// One exposure: the rows that share its (file, frame).
struct StarFrame {
  std::size_t file = 0;
  long long frame = 0;
  std::vector<std::size_t> rows;
};

/// Groups rows by (file, frame), in order of first appearance.
std::vector<StarFrame> group_frames(std::span<const std::size_t> row_file, std::span<const long long> row_frame);

/// The frame's attitude C (b ≈ C·r) under the change, from its rows.
Eigen::Matrix3d frame_attitude(const RecalStars& s, std::span<const std::size_t> rows, const OpticsDelta& c);
/// (ΔLx, ΔLy) of a star, radians (docs/conventions.md, eqs. 11-12 of the paper).
Eigen::Vector2d star_residual(const RecalStars& s, std::size_t row, const Eigen::Matrix3d& att, const OpticsDelta& c);

struct RejectedStar {
  std::size_t row = 0;
  double residual_rad = 0.0;  ///< off its frame's fit when dropped
};
struct Screening {
  std::vector<StarFrame> frames;          ///< frames with at least kMinStarsPerFrame kept stars
  std::vector<RejectedStar> rejected;     ///< stars dropped as misidentified
  std::vector<StarFrame> skipped;         ///< frames left with too few stars (their rows are not fitted)
  double pooled_sigma_rad = 0.0;          ///< robust per-axis σ of the kept residuals
};
inline constexpr std::size_t kMinStarsPerFrame = 4;
inline constexpr double kRejectSigma = 5.0;

/// Per frame: fit, drop the star farthest off if it is beyond 5σ (σ from the
/// frame's own median residual, and from the pooled robust σ of all frames),
/// refit, until none is; a star within `floor_rad` is never dropped.
Screening screen_frames(const RecalStars& s, std::span<const StarFrame> frames, const OpticsDelta& c, double floor_rad);

struct FreeParameters {
  bool focal = true, principal_point = true, radial = true;
};

struct OpticsFit {
  OpticsDelta change;
  std::array<std::string, 4> names{"focal_length", "principal_point_x", "principal_point_y", "radial"};
  std::array<bool, 4> free{};
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  ///< px², zero rows/columns for fixed parameters
  std::size_t residuals = 0;     ///< 2 per star
  std::size_t frames = 0;
  double rms_rad = 0.0;          ///< per axis
  int iterations = 0;
  std::string lm_status;
};

/// Least squares over the frames (all their rows), starting at `start`.
OpticsFit fit_optics_change(const RecalStars& s, std::span<const StarFrame> frames, const FreeParameters& free,
                            const OpticsDelta& start = {});

struct ResidualPoint {
  std::size_t row = 0;
  double ex_arcsec = 0.0, ey_arcsec = 0.0;  ///< ΔLx, ΔLy
};
struct HoldoutFigures {
  double x_3sigma_arcsec = 0.0, y_3sigma_arcsec = 0.0;
  double x_rms_arcsec = 0.0, y_rms_arcsec = 0.0;
  std::size_t stars = 0;
  std::vector<ResidualPoint> points;
};
struct Holdout {
  int folds = 0;
  std::vector<std::vector<std::size_t>> fitted;  ///< per fold: indices (into frames) fitted
  std::vector<std::vector<std::size_t>> scored;  ///< per fold: indices scored
  HoldoutFigures before, after;                  ///< base optics, and each fold's fit
  std::vector<OpticsDelta> fold_changes;
};
/// The fold of frame k is k mod folds (folds = min(5, frames)).
Holdout kfold_holdout(const RecalStars& s, std::span<const StarFrame> frames, const FreeParameters& free);

/// The residuals (arcsec) of every star of the frames under the change,
/// each frame after its own attitude; appended to `out`.
void score_frames(const RecalStars& s, std::span<const StarFrame> frames, const OpticsDelta& c,
                  std::vector<ResidualPoint>& out);

/// 3σ and rms of the residual components (arcsec).
HoldoutFigures residual_figures(std::vector<ResidualPoint> points);

}  // namespace starcal::ground
