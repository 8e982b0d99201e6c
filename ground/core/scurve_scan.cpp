#include "starcal/ground/core/scurve_scan.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace starcal::ground {

namespace {

/// Union-find over positions: two positions closer than the gap (in both
/// angles) are one site. Positions are swept in azimuth order, so only
/// neighbours within the gap in azimuth are compared.
std::vector<int> site_labels(std::span<const TurntableRow> rows) {
  const std::size_t n = rows.size();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto find = [&](std::size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) {
              if (rows[a].azimuth_deg != rows[b].azimuth_deg) return rows[a].azimuth_deg < rows[b].azimuth_deg;
              return rows[a].elevation_deg < rows[b].elevation_deg;
            });
  for (std::size_t i = 0; i < n; ++i) {
    const auto& ri = rows[order[i]];
    for (std::size_t k = i + 1; k < n; ++k) {
      const auto& rk = rows[order[k]];
      if (rk.azimuth_deg - ri.azimuth_deg > kScanSiteGapDeg) break;
      if (std::abs(rk.elevation_deg - ri.elevation_deg) > kScanSiteGapDeg) continue;
      parent[find(order[i])] = find(order[k]);
      // Rows of one position are exact repeats: once joined, the next
      // distinct azimuth is what matters (keeps the sweep linear on repeats).
      if (rk.azimuth_deg == ri.azimuth_deg && rk.elevation_deg == ri.elevation_deg) break;
    }
  }
  // Labels in order of first appearance in the file.
  std::vector<int> label(n, -1), root_label(n, -1);
  int next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t r = find(k);
    if (root_label[r] < 0) root_label[r] = next++;
    label[k] = root_label[r];
  }
  return label;
}

}  // namespace

Scan build_scan(std::span<const TurntableRow> rows, std::span<const std::size_t> lines, std::string_view source,
                const CampaignOptions& options) {
  if (rows.size() != lines.size()) throw std::invalid_argument("build_scan: rows and lines differ in size");
  if (rows.empty()) throw std::runtime_error(std::string(source) + ":0: no frames");
  Scan scan;
  scan.source = std::string(source);
  scan.total_frames = rows.size();
  const std::vector<int> label = site_labels(rows);
  const int sites = *std::max_element(label.begin(), label.end()) + 1;
  CampaignOptions site_options = options;
  site_options.angle_tolerance_deg = options.angle_tolerance_deg > 0.0
                                         ? std::min(options.angle_tolerance_deg, kScanAngleToleranceDeg)
                                         : kScanAngleToleranceDeg;
  for (int s = 0; s < sites; ++s) {
    std::vector<TurntableRow> site_rows;
    std::vector<std::size_t> site_lines;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (label[k] != s) continue;
      site_rows.push_back(rows[k]);
      site_lines.push_back(lines[k]);
    }
    // The campaign reader: grouping per position, ≥ 2 frames each, pooled clip.
    const Campaign c = build_campaign(site_rows, site_lines, source, site_options);
    ScanSite site;
    site.first_line = site_lines.front();
    site.frames = c.total_frames;
    site.rejected_frames = c.rejected.size();
    site.noise_x_px = c.noise_x_px;
    site.noise_y_px = c.noise_y_px;
    for (const auto& n : c.nodes) {
      if (!n.present) continue;
      site.points.push_back({n.azimuth_deg, n.elevation_deg, n.x_px, n.y_px, n.frames_used, n.first_line, n.frames});
      site.azimuth_deg += n.azimuth_deg;
      site.elevation_deg += n.elevation_deg;
    }
    site.azimuth_deg /= static_cast<double>(site.points.size());
    site.elevation_deg /= static_cast<double>(site.points.size());
    std::sort(site.points.begin(), site.points.end(),
              [](const ScanPoint& a, const ScanPoint& b) { return a.line < b.line; });
    scan.sites.push_back(std::move(site));
  }
  return scan;
}

Scan read_scan_csv(const std::filesystem::path& path, const CampaignOptions& options, const TurntableFormat& format) {
  std::vector<TurntableRow> rows;
  std::vector<std::size_t> lines;
  read_turntable_rows(path, rows, lines, format);
  return build_scan(rows, lines, path.string(), options);
}

}  // namespace starcal::ground
