#include "starcal/ground/core/campaign.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "starcal/ground/io/csv.hpp"

namespace starcal::ground {

namespace {

constexpr std::array<std::string_view, 4> kColumns{"azimuth_deg", "elevation_deg", "x_px", "y_px"};

/// "SOURCE:LINE: reason", or "SOURCE: reason" when no line applies.
[[noreturn]] void fail(std::string_view source, std::size_t line, const std::string& reason) {
  throw std::runtime_error(std::string(source) + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + reason);
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// Sorted cluster centres of values (consecutive sorted values within tol
/// belong to one cluster), and each value's cluster index.
std::vector<double> cluster(const std::vector<double>& values, double tol, std::vector<int>& index_of) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> centres;
  index_of.assign(values.size(), -1);
  double start = 0.0, sum = 0.0;
  int count = 0;
  for (std::size_t k : order) {
    if (count == 0 || values[k] - start > tol) {
      if (count > 0) centres.push_back(sum / count);
      start = values[k];
      sum = 0.0;
      count = 0;
    }
    sum += values[k];
    ++count;
    index_of[k] = static_cast<int>(centres.size());
  }
  if (count > 0) centres.push_back(sum / count);
  return centres;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
  // Halves first: 0.5·(lo + hi) overflows for values near 1e308 (a node of
  // such frames would then lose every frame to the clip and pass as missing
  // instead of being refused); for every other value the two are the same
  // number, halving being exact.
  return 0.5 * lo + 0.5 * hi;
}

}  // namespace

double wrap_angle_deg(double a) {
  if (a > -180.0 && a <= 180.0) return a;  // already in range: untouched, bit for bit
  double w = std::fmod(a, 360.0);         // exact
  if (w > 180.0) {
    w -= 360.0;  // exact (the operands are within a factor 2)
  } else if (w <= -180.0) {
    w += 360.0;
  }
  // w is exact, but it carries the rounding of the larger number a (361.8 is
  // stored 1.1e-14 above 1.8 + 360). Recover the shortest decimal within that
  // rounding, i.e. what was written less the turns, so that 1.8, 361.8 and
  // -358.2 all give the double of 1.8 and the campaigns fit to the same bytes.
  const double mag = std::abs(a);
  const double tolerance = 0.5 * (std::nextafter(mag, HUGE_VAL) - mag) * (63.0 / 64.0);
  for (int digits = 1; digits <= 17; ++digits) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*g", digits, w);
    double c = 0.0;
    const auto r = std::from_chars(buf, buf + std::strlen(buf), c);
    if (r.ec == std::errc{} && std::abs(c - w) <= tolerance) {
      w = c;
      break;
    }
  }
  if (w <= -180.0) w = 180.0;  // the decimal reached the open end of the interval
  return w == 0.0 ? 0.0 : w;   // no negative zero
}

void wrap_turntable_angles(std::vector<TurntableRow>& rows, std::span<const std::size_t> lines, std::string_view source) {
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::pair<double*, const char*> angles[] = {{&rows[k].azimuth_deg, "azimuth_deg"},
                                                      {&rows[k].elevation_deg, "elevation_deg"}};
    for (const auto& [value, column] : angles) {
      if (!(*value >= kMinAngleDeg && *value <= kMaxAngleDeg)) {
        fail(source, lines[k],
             std::string("column '") + column + "': " + fmt(*value) + " deg is out of range: turntable angles are read in [" +
                 fmt(kMinAngleDeg) + ", " + fmt(kMaxAngleDeg) + "] deg");
      }
      *value = wrap_angle_deg(*value);
    }
  }
}

std::size_t Campaign::present_count() const {
  return static_cast<std::size_t>(std::count_if(nodes.begin(), nodes.end(), [](const CampaignNode& n) { return n.present; }));
}

Campaign build_campaign(std::span<const TurntableRow> rows, std::span<const std::size_t> lines,
                        std::string_view source, const CampaignOptions& opt) {
  if (rows.size() != lines.size()) throw std::invalid_argument("build_campaign: rows and lines differ in size");
  if (rows.empty()) fail(source, 0, "no frames");
  Campaign c;
  c.source = std::string(source);
  c.total_frames = rows.size();
  std::vector<double> az(rows.size()), el(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    az[k] = rows[k].azimuth_deg;
    el[k] = rows[k].elevation_deg;
  }
  std::vector<int> ia_of, ie_of;
  c.azimuths_deg = cluster(az, opt.angle_tolerance_deg, ia_of);
  c.elevations_deg = cluster(el, opt.angle_tolerance_deg, ie_of);
  const int naz = c.n_az(), nel = c.n_el();
  if (naz < 3 || nel < 3) {
    fail(source, lines[0],
         "no lattice: the frames use " + std::to_string(naz) + " distinct azimuth(s) and " + std::to_string(nel) +
             " distinct elevation(s); a campaign needs a lattice of at least 3 x 3");
  }
  // A lattice uses every azimuth at at least half the elevations (checked
  // below), so it has at least naz*nel/2 distinct nodes, each with a frame:
  // more lattice points than twice the frames is no lattice. Refused here,
  // before the naz x nel grid is allocated and before naz*nel can overflow
  // (reliability finding: 50 000 scattered points exhausted the memory).
  if (static_cast<std::size_t>(naz) * static_cast<std::size_t>(nel) > 2u * rows.size()) {
    fail(source, lines[0],
         "no lattice: the frames use " + std::to_string(naz) + " distinct azimuths and " + std::to_string(nel) +
             " distinct elevations, more than " + std::to_string(rows.size()) +
             " frames can cover; the points are off any lattice");
  }
  // Occupancy of the lattice, from the distinct (az, el) pairs only: a
  // scatter of points has as many distinct values as points, and a dense
  // naz × nel table of it would not fit in memory.
  std::vector<std::size_t> first_line_az(static_cast<std::size_t>(naz), SIZE_MAX);
  std::vector<std::size_t> first_line_el(static_cast<std::size_t>(nel), SIZE_MAX);
  std::vector<std::uint64_t> keys(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    keys[k] = static_cast<std::uint64_t>(ia_of[k]) * static_cast<std::uint64_t>(nel) + static_cast<std::uint64_t>(ie_of[k]);
    auto& fa = first_line_az[static_cast<std::size_t>(ia_of[k])];
    auto& fe = first_line_el[static_cast<std::size_t>(ie_of[k])];
    fa = std::min(fa, lines[k]);
    fe = std::min(fe, lines[k]);
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<int> used_az(static_cast<std::size_t>(naz), 0), used_el(static_cast<std::size_t>(nel), 0);
  for (std::uint64_t key : keys) {
    ++used_az[static_cast<std::size_t>(key / static_cast<std::uint64_t>(nel))];
    ++used_el[static_cast<std::size_t>(key % static_cast<std::uint64_t>(nel))];
  }
  // A point off the lattice shows up as an azimuth (or elevation) value that
  // only a few nodes use.
  for (int a = 0; a < naz; ++a) {
    const int used = used_az[static_cast<std::size_t>(a)];
    if (2 * used < nel || used < 2) {
      fail(source, first_line_az[static_cast<std::size_t>(a)],
           "point off the lattice: azimuth " + fmt(c.azimuths_deg[static_cast<std::size_t>(a)]) + " deg is used by only " +
               std::to_string(used) + " of " + std::to_string(nel) + " elevations");
    }
  }
  for (int e = 0; e < nel; ++e) {
    const int used = used_el[static_cast<std::size_t>(e)];
    if (2 * used < naz || used < 2) {
      fail(source, first_line_el[static_cast<std::size_t>(e)],
           "point off the lattice: elevation " + fmt(c.elevations_deg[static_cast<std::size_t>(e)]) +
               " deg is used by only " + std::to_string(used) + " of " + std::to_string(naz) + " azimuths");
    }
  }
  // Now naz·nel ≤ 2·(distinct nodes) ≤ 2·rows: the dense table is bounded.
  std::vector<std::vector<std::size_t>> frames_of(static_cast<std::size_t>(naz * nel));
  for (std::size_t k = 0; k < rows.size(); ++k) frames_of[static_cast<std::size_t>(ia_of[k] * nel + ie_of[k])].push_back(k);
  c.nodes.resize(frames_of.size());
  std::size_t present = 0;
  for (int a = 0; a < naz; ++a) {
    for (int e = 0; e < nel; ++e) {
      CampaignNode& n = c.node(a, e);
      n.ia = a;
      n.ie = e;
      n.azimuth_deg = c.azimuths_deg[static_cast<std::size_t>(a)];
      n.elevation_deg = c.elevations_deg[static_cast<std::size_t>(e)];
      const auto& f = frames_of[static_cast<std::size_t>(a * nel + e)];
      n.frames = static_cast<int>(f.size());
      if (!f.empty()) {
        n.first_line = lines[f.front()];
        ++present;
      }
      if (f.size() == 1) {
        fail(source, lines[f.front()],
             "node (azimuth " + fmt(n.azimuth_deg) + ", elevation " + fmt(n.elevation_deg) +
                 " deg) has a single frame: the robust average and the noise estimate need at least 2 "
                 "frames per node");
      }
    }
  }
  if (present < 9) {
    fail(source, lines[0], "too few nodes: " + std::to_string(present) + " lattice nodes hold frames, at least 9 are needed");
  }
  // Pooled robust clip (median ± k·σ, σ = 1.4826·MAD over all nodes' deviations).
  std::vector<double> med_x(frames_of.size()), med_y(frames_of.size());
  std::vector<double> dev_x, dev_y;
  dev_x.reserve(rows.size());
  dev_y.reserve(rows.size());
  for (std::size_t n = 0; n < frames_of.size(); ++n) {
    if (frames_of[n].empty()) continue;
    std::vector<double> xs, ys;
    for (std::size_t k : frames_of[n]) {
      xs.push_back(rows[k].x_px);
      ys.push_back(rows[k].y_px);
    }
    med_x[n] = median(xs);
    med_y[n] = median(ys);
    for (std::size_t k : frames_of[n]) {
      dev_x.push_back(std::abs(rows[k].x_px - med_x[n]));
      dev_y.push_back(std::abs(rows[k].y_px - med_y[n]));
    }
  }
  c.clip_sigma_x_px = 1.4826 * median(dev_x);
  c.clip_sigma_y_px = 1.4826 * median(dev_y);
  // Noise-free data has σ = 0; a floor keeps exact repeats from being rejected.
  const double lim_x = std::max(opt.clip_sigmas * c.clip_sigma_x_px, 1e-9);
  const double lim_y = std::max(opt.clip_sigmas * c.clip_sigma_y_px, 1e-9);
  double ss_x = 0.0, ss_y = 0.0;
  std::size_t dof = 0;
  for (int a = 0; a < naz; ++a) {
    for (int e = 0; e < nel; ++e) {
      const std::size_t n = static_cast<std::size_t>(a * nel + e);
      CampaignNode& node = c.node(a, e);
      double sx = 0.0, sy = 0.0;
      std::vector<std::size_t> kept;
      for (std::size_t k : frames_of[n]) {
        const double dx = rows[k].x_px - med_x[n], dy = rows[k].y_px - med_y[n];
        if (std::abs(dx) > lim_x || std::abs(dy) > lim_y) {
          c.rejected.push_back({lines[k], a, e, dx, dy});
          continue;
        }
        kept.push_back(k);
        sx += rows[k].x_px;
        sy += rows[k].y_px;
      }
      node.frames_used = static_cast<int>(kept.size());
      node.present = !kept.empty();
      if (!node.present) continue;
      node.x_px = sx / static_cast<double>(kept.size());
      node.y_px = sy / static_cast<double>(kept.size());
      if (!std::isfinite(node.x_px) || !std::isfinite(node.y_px)) {
        // The sum overflowed (frames near 1e308): the mean as the median plus
        // the mean deviation, so the node keeps its (absurd) place and the
        // fit refuses it at its line instead of the node passing as missing.
        double dx = 0.0, dy = 0.0;
        for (std::size_t k : kept) {
          dx += (rows[k].x_px - med_x[n]) / static_cast<double>(kept.size());
          dy += (rows[k].y_px - med_y[n]) / static_cast<double>(kept.size());
        }
        node.x_px = med_x[n] + dx;
        node.y_px = med_y[n] + dy;
        if (!std::isfinite(node.x_px) || !std::isfinite(node.y_px)) {
          fail(source, node.first_line,
               "node (azimuth " + fmt(node.azimuth_deg) + ", elevation " + fmt(node.elevation_deg) +
                   " deg): the mean centroid overflows");
        }
      }
      for (std::size_t k : kept) {
        ss_x += (rows[k].x_px - node.x_px) * (rows[k].x_px - node.x_px);
        ss_y += (rows[k].y_px - node.y_px) * (rows[k].y_px - node.y_px);
      }
      dof += kept.size() - 1;
    }
  }
  if (dof > 0) {
    c.noise_x_px = std::sqrt(ss_x / static_cast<double>(dof));
    c.noise_y_px = std::sqrt(ss_y / static_cast<double>(dof));
  }
  if (c.present_count() < 9) {
    fail(source, lines[0], "too few nodes after rejecting outlier frames: " + std::to_string(c.present_count()));
  }
  return c;
}

void read_turntable_rows(const std::filesystem::path& path, std::vector<TurntableRow>& rows,
                         std::vector<std::size_t>& lines) {
  const CsvColumns csv = read_numeric_csv(path, kColumns);
  rows.resize(csv.rows());
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    rows[r] = {csv.columns[0][r], csv.columns[1][r], csv.columns[2][r], csv.columns[3][r]};
  }
  lines = csv.line_numbers;
}

Campaign read_campaign_csv(const std::filesystem::path& path, const CampaignOptions& options) {
  std::vector<TurntableRow> rows;
  std::vector<std::size_t> lines;
  read_turntable_rows(path, rows, lines);
  wrap_turntable_angles(rows, lines, path.string());
  return build_campaign(rows, lines, path.string(), options);
}

Campaign parse_campaign_csv_text(std::string_view text, std::string_view name, const CampaignOptions& options) {
  const CsvColumns csv = read_numeric_csv_text(text, name, kColumns);
  std::vector<TurntableRow> rows(csv.rows());
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    rows[r] = {csv.columns[0][r], csv.columns[1][r], csv.columns[2][r], csv.columns[3][r]};
  }
  wrap_turntable_angles(rows, csv.line_numbers, name);
  return build_campaign(rows, csv.line_numbers, name, options);
}

std::vector<TurntablePoint> group_points(std::span<const TurntableRow> rows, std::span<const std::size_t> lines,
                                         double tol) {
  std::vector<std::size_t> order(rows.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (rows[a].azimuth_deg != rows[b].azimuth_deg) return rows[a].azimuth_deg < rows[b].azimuth_deg;
    return rows[a].elevation_deg < rows[b].elevation_deg;
  });
  std::vector<TurntablePoint> out;
  std::vector<bool> used(rows.size(), false);
  for (std::size_t oi = 0; oi < order.size(); ++oi) {
    const std::size_t k = order[oi];
    if (used[k]) continue;
    TurntablePoint p;
    p.azimuth_deg = rows[k].azimuth_deg;
    p.elevation_deg = rows[k].elevation_deg;
    p.line = lines[k];
    double sx = 0.0, sy = 0.0;
    for (std::size_t oj = oi; oj < order.size(); ++oj) {
      const std::size_t m = order[oj];
      if (rows[m].azimuth_deg - p.azimuth_deg > tol) break;
      if (used[m] || std::abs(rows[m].elevation_deg - p.elevation_deg) > tol) continue;
      used[m] = true;
      sx += rows[m].x_px;
      sy += rows[m].y_px;
      p.line = std::min(p.line, lines[m]);
      ++p.frames;
    }
    p.x_px = sx / p.frames;
    p.y_px = sy / p.frames;
    out.push_back(p);
  }
  std::sort(out.begin(), out.end(), [](const TurntablePoint& a, const TurntablePoint& b) { return a.line < b.line; });
  return out;
}

std::vector<TurntablePoint> read_validation_csv(const std::filesystem::path& path, double tol) {
  std::vector<TurntableRow> rows;
  std::vector<std::size_t> lines;
  read_turntable_rows(path, rows, lines);
  wrap_turntable_angles(rows, lines, path.string());
  return group_points(rows, lines, tol);
}

}  // namespace starcal::ground
