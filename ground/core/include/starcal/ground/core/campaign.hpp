// A turntable calibration campaign (the paper's §1): frames grouped
// into nodes of the (azimuth × elevation) lattice and averaged robustly.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "starcal/ground/io/turntable_rows.hpp"

namespace starcal::ground {

struct CampaignOptions {
  /// Two angles closer than this are the same turntable position.
  double angle_tolerance_deg = 1e-3;
  /// Frames farther than clip_sigmas·σ from their node's median are rejected;
  /// σ = 1.4826·MAD pooled over every node's deviations, per axis.
  double clip_sigmas = 5.0;
};

/// One lattice node: its turntable pose and its robust-mean centroid.
struct CampaignNode {
  int ia = 0;  ///< azimuth index (ascending azimuth)
  int ie = 0;  ///< elevation index (ascending elevation)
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
Campaign read_campaign_csv(const std::filesystem::path& path, const CampaignOptions& options = {});
Campaign parse_campaign_csv_text(std::string_view text, std::string_view name,
                                 const CampaignOptions& options = {});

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
                                                double angle_tolerance_deg = 1e-3);

/// The rows of a CSV with the campaign columns, and their line numbers.
void read_turntable_rows(const std::filesystem::path& path, std::vector<TurntableRow>& rows,
                         std::vector<std::size_t>& lines);

}  // namespace starcal::ground
