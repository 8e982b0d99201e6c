// A sub-pixel turntable scan: the measurement that determines the
// centroider's pixel-phase (S-curve) bias. At a few field sites the turntable
// steps the star by a fraction of a pixel over about one pixel on each axis,
// several frames per step. Same columns as a campaign
// (azimuth_deg,elevation_deg,x_px,y_px, one row per frame).
//
// Sites are found from the rows themselves (turntable positions closer than
// kScanSiteGapDeg to one another belong to one site); each site is then read
// exactly like a campaign (build_campaign: the same grouping of frames per
// position and the same pooled robust clip), so a scan of any number of sites
// with irregular steps is accepted as long as each site's positions form a
// (possibly uneven) lattice.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "starcal/ground/core/campaign.hpp"

namespace starcal::ground {

/// Positions of one site lie within this of another position of the site.
inline constexpr double kScanSiteGapDeg = 0.1;
/// Two scan angles closer than this are the same turntable position (a scan
/// steps by ~1/12 px, a few arcseconds: finer than a campaign's tolerance).
inline constexpr double kScanAngleToleranceDeg = 2e-4;

/// One averaged scan position.
struct ScanPoint {
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  double x_px = 0.0;  ///< robust mean of the frames (measured centroid)
  double y_px = 0.0;
  int frames_used = 0;
  std::size_t line = 0;  ///< first line of the position in the file
  int frames = 0;        ///< frames in the file (before the clip)
};

struct ScanSite {
  double azimuth_deg = 0.0;  ///< mean over the site's positions
  double elevation_deg = 0.0;
  std::size_t first_line = 0;
  std::size_t frames = 0;
  std::size_t rejected_frames = 0;
  double noise_x_px = 0.0, noise_y_px = 0.0;  ///< per-frame noise measured at the site
  std::vector<ScanPoint> points;
};

struct Scan {
  std::string source;  ///< file name for messages
  std::size_t total_frames = 0;
  std::vector<ScanSite> sites;  ///< in order of first appearance in the file
};

/// Groups rows into sites and reads each like a campaign. Errors are
/// "SOURCE:LINE: reason" (the campaign reader's, for a site's frames).
Scan build_scan(std::span<const TurntableRow> rows, std::span<const std::size_t> lines, std::string_view source,
                const CampaignOptions& options = {});
Scan read_scan_csv(const std::filesystem::path& path, const CampaignOptions& options = {},
                   const TurntableFormat& format = {});

}  // namespace starcal::ground
