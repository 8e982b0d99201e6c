// A turntable calibration campaign (the paper's §1): frames grouped
// into nodes of the (azimuth × elevation) lattice and averaged robustly.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <array>

#include "starcal/ground/io/column_names.hpp"
#include "starcal/ground/io/csv.hpp"
#include "starcal/ground/io/turntable_rows.hpp"

namespace starcal::ground {

/// Rows are grouped into lattice nodes per axis: two azimuths (elevations)
/// closer than the tolerance are one lattice value. Derived by default from
/// the file's lattice spacing: kNodeToleranceFraction of the smallest gap
/// between neighbouring values that is at least 1/8 of the largest gap, so
/// that measured encoder angles, which scatter about the commanded pose,
/// fall into their nodes while neighbouring nodes stay apart.
inline constexpr double kNodeToleranceFraction = 0.25;
/// The tolerance of an axis with a single value (no spacing to derive from).
inline constexpr double kFallbackNodeToleranceDeg = 1e-3;
/// Validation rows of one position are averaged when this close (and no
/// node tolerance is given): a validation file usually holds one row per position.
inline constexpr double kPointToleranceDeg = 1e-3;

struct CampaignOptions {
  /// Two angles closer than this are the same turntable position; 0 (the
  /// default): derived from the lattice spacing (kNodeToleranceFraction).
  double angle_tolerance_deg = 0.0;
  /// Frames farther than clip_sigmas·σ from their node's median are rejected;
  /// σ = 1.4826·MAD pooled over every node's deviations, per axis.
  double clip_sigmas = 5.0;
};

/// The tolerance validation points are grouped with: the node tolerance
/// when one is given, else kPointToleranceDeg.
inline double point_tolerance_deg(const CampaignOptions& o) {
  return o.angle_tolerance_deg > 0.0 ? o.angle_tolerance_deg : kPointToleranceDeg;
}

/// One lattice node: its turntable pose and its robust-mean centroid.
struct CampaignNode {
  int ia = 0;  ///< azimuth index (ascending azimuth)
  int ie = 0;  ///< elevation index (ascending elevation)
  /// The node's direction: the mean measured angles of its kept frames (a
  /// node without frames: the lattice values).
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  bool present = false;  ///< false: no frames (or every frame rejected)
  double x_px = 0.0;
  double y_px = 0.0;
  int frames = 0;       ///< frames in the file
  int frames_used = 0;  ///< frames kept by the clip
  std::size_t first_line = 0;
};

struct RejectedFrame {
  std::size_t line = 0;
  int ia = 0, ie = 0;
  double dx_px = 0.0, dy_px = 0.0;  ///< deviation from the node median
};

struct Campaign {
  std::string source;                 ///< file name for messages
  std::vector<double> azimuths_deg;   ///< sorted lattice values
  std::vector<double> elevations_deg;
  std::vector<CampaignNode> nodes;    ///< index ia * n_el() + ie
  std::size_t total_frames = 0;
  std::vector<RejectedFrame> rejected;
  double noise_x_px = 0.0;  ///< measured per-frame centroid noise (1σ), kept frames
  double noise_y_px = 0.0;
  double clip_sigma_x_px = 0.0;  ///< the pooled robust σ the clip used
  double clip_sigma_y_px = 0.0;
  double azimuth_tolerance_deg = 0.0;    ///< the node tolerance the grouping used, per axis
  double elevation_tolerance_deg = 0.0;

  int n_az() const { return static_cast<int>(azimuths_deg.size()); }
  int n_el() const { return static_cast<int>(elevations_deg.size()); }
  const CampaignNode& node(int ia, int ie) const { return nodes[static_cast<std::size_t>(ia * n_el() + ie)]; }
  CampaignNode& node(int ia, int ie) { return nodes[static_cast<std::size_t>(ia * n_el() + ie)]; }
  std::size_t present_count() const;
};

/// Turntable angles as read from a file: azimuth 0 and elevation 0 point
/// along the optical axis, and angles written in [kMinAngleDeg, kMaxAngleDeg]
/// (so −180..180, 0..360 and either shifted by a turn either way) are wrapped into
/// (−180°, 180°] before the lattice and the core field are found; angles
/// outside that span are refused at their line.
inline constexpr double kMinAngleDeg = -720.0;
inline constexpr double kMaxAngleDeg = 720.0;

/// `a` wrapped into (−180, 180]. A value already there is returned as is; a
/// wrapped one is the double of the shortest decimal within the rounding of
/// `a` (361.8 gives exactly the double of 1.8), so that a campaign and the
/// same campaign written a turn away give the same table, byte for byte.
double wrap_angle_deg(double a);

/// Checks the turntable angles of every row (in [kMinAngleDeg, kMaxAngleDeg],
/// else "SOURCE:LINE: reason") and wraps them (wrap_angle_deg).
void wrap_turntable_angles(std::vector<TurntableRow>& rows, std::span<const std::size_t> lines, std::string_view source);

/// Builds the campaign from frames. Errors ("SOURCE:LINE: reason"): fewer than
/// 3 distinct azimuths or elevations (no lattice), a point off the lattice (an
/// azimuth or elevation used by fewer than half of the other axis' values),
/// fewer than 9 nodes, a node with a single frame (the robust average and the
/// noise estimate need repeated frames: at least 2 per node).
Campaign build_campaign(std::span<const TurntableRow> rows, std::span<const std::size_t> lines,
                        std::string_view source, const CampaignOptions& options = {});

/// Reads the frames (read_turntable_rows), wraps the angles
/// (wrap_angle_deg) and builds the campaign.
Campaign read_campaign_csv(const std::filesystem::path& path, const CampaignOptions& options = {},
                           const TurntableFormat& format = {});
Campaign parse_campaign_csv_text(std::string_view text, std::string_view name,
                                 const CampaignOptions& options = {}, const TurntableFormat& format = {});

/// A turntable position measured off the lattice (a validation point): the
/// mean of the rows with that (azimuth, elevation).
struct TurntablePoint {
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  double x_px = 0.0;
  double y_px = 0.0;
  int frames = 0;
  std::size_t line = 0;
};

/// Groups rows by (azimuth, elevation) within the tolerance (plain mean: a
/// validation file usually holds one averaged row per position).
std::vector<TurntablePoint> group_points(std::span<const TurntableRow> rows,
                                         std::span<const std::size_t> lines,
                                         double angle_tolerance_deg = 1e-3);
std::vector<TurntablePoint> read_validation_csv(const std::filesystem::path& path,
                                                double angle_tolerance_deg = 1e-3, const TurntableFormat& format = {});

/// The rows of a CSV with the campaign columns (named as `format` says;
/// azimuth_deg, elevation_deg, x_px, y_px by default), their angles in
/// degrees, and their line numbers.
void read_turntable_rows(const std::filesystem::path& path, std::vector<TurntableRow>& rows,
                         std::vector<std::size_t>& lines, const TurntableFormat& format = {});

/// The file's names of the four campaign columns.
std::array<std::string_view, 4> turntable_columns(const TurntableFormat& format);
/// Rows from the four campaign columns (the first four of `csv`), angles
/// converted from format.angle_unit to degrees.
std::vector<TurntableRow> turntable_rows_of(const CsvColumns& csv, const TurntableFormat& format);

/// A campaign lattice narrower than this (every |angle| within it) cannot be
/// in degrees: a star tracker's field is degrees wide, and 0.3 deg is about
/// 5 mrad; such angles are radians (or another unit) read as degrees.
inline constexpr double kSmallestLatticeHalfSpanDeg = 0.3;
/// Refuses ("SOURCE:LINE: reason", with the --angle-unit hint) campaign rows
/// whose angles all lie within +-kSmallestLatticeHalfSpanDeg.
void check_angles_in_degrees(std::span<const TurntableRow> rows, std::span<const std::size_t> lines,
                             std::string_view source);

}  // namespace starcal::ground
