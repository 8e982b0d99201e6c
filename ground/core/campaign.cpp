#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/io/input_error.hpp"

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

/// What a failed grouping tells the user: the tolerances used and what to do.
std::string grouping_hint(double az_tol, double el_tol, bool derived) {
  return " (rows are one node when their azimuths agree within " + number_text(az_tol) + " deg, elevations within " +
         number_text(el_tol) + " deg" + (derived ? ", derived from the lattice spacing" : ", as --node-tolerance-deg set") +
         "; angles scattering more, or a pose off the lattice, break this: check the angle columns and --angle-unit, "
         "or set --node-tolerance-deg)";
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

/// The node tolerance of one axis derived from its lattice spacing: the
/// smallest gap between neighbouring sorted values that exceeds
/// kSpacingToScatter times their median gap, times kNodeToleranceFraction.
/// Every lattice value holds at least 2 rows, so more than half of the gaps
/// lie within a node: the median gap measures the scatter of measured angles
/// about their pose (0 for commanded angles). No such gap (one value, or
/// scatter too wide for any lattice): the fixed fallback, and the lattice
/// check refuses the file.
double derived_tolerance(std::vector<double> values) {
  constexpr double kSpacingToScatter = 1000.0;
  std::sort(values.begin(), values.end());
  if (values.size() < 2) return kFallbackNodeToleranceDeg;
  std::vector<double> gaps(values.size() - 1);
  for (std::size_t k = 1; k < values.size(); ++k) gaps[k - 1] = values[k] - values[k - 1];
  const double scatter = median(gaps);
  double spacing = HUGE_VAL;
  for (const double gap : gaps) {
    if (gap > kSpacingToScatter * scatter) spacing = std::min(spacing, gap);
  }
  return spacing < HUGE_VAL ? kNodeToleranceFraction * spacing : kFallbackNodeToleranceDeg;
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
        fail_at(source, lines[k],
             std::string("column '") + column + "': " + number_text(*value) + " deg is out of range: turntable angles are read in [" +
                 number_text(kMinAngleDeg) + ", " + number_text(kMaxAngleDeg) + "] deg");
      }
      *value = wrap_angle_deg(*value);
    }
  }
}

std::size_t Campaign::present_count() const {
  return static_cast<std::size_t>(std::count_if(nodes.begin(), nodes.end(), [](const CampaignNode& n) { return n.present; }));
}

namespace {

/// The rows grouped into lattice values: each row's azimuth and elevation
/// index, and the hint every grouping error ends with.
struct LatticeGrouping {
  std::vector<int> ia_of, ie_of;
  std::string hint;
};

/// What the steps of build_campaign read: the rows, their lines and file.
struct CampaignRows {
  std::span<const TurntableRow> rows;
  std::span<const std::size_t> lines;
  std::string_view source;
};

/// Step 1: the distinct azimuths and elevations (clusters within the node
/// tolerance), refused unless they can form a lattice of at least 3 x 3.
LatticeGrouping group_lattice_values(Campaign& c, const CampaignRows& in, const CampaignOptions& opt) {
  const auto& rows = in.rows;
  std::vector<double> az(rows.size()), el(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    az[k] = rows[k].azimuth_deg;
    el[k] = rows[k].elevation_deg;
  }
  LatticeGrouping g;
  const bool derived = !(opt.angle_tolerance_deg > 0.0);
  c.azimuth_tolerance_deg = derived ? derived_tolerance(az) : opt.angle_tolerance_deg;
  c.elevation_tolerance_deg = derived ? derived_tolerance(el) : opt.angle_tolerance_deg;
  c.azimuths_deg = cluster(az, c.azimuth_tolerance_deg, g.ia_of);
  c.elevations_deg = cluster(el, c.elevation_tolerance_deg, g.ie_of);
  g.hint = grouping_hint(c.azimuth_tolerance_deg, c.elevation_tolerance_deg, derived);
  const int naz = c.n_az(), nel = c.n_el();
  if (naz < 3 || nel < 3) {
    fail_at(in.source, in.lines[0],
         "no lattice: the frames use " + std::to_string(naz) + " distinct azimuth(s) and " + std::to_string(nel) +
             " distinct elevation(s); a campaign needs a lattice of at least 3 x 3" + g.hint);
  }
  // A lattice uses every azimuth at at least half the elevations (checked
  // below), so it has at least naz*nel/2 distinct nodes, each with a frame:
  // more lattice points than twice the frames is no lattice. Refused here,
  // before the naz x nel grid is allocated and before naz*nel can overflow
  // (reliability finding: 50 000 scattered points exhausted the memory).
  if (static_cast<std::size_t>(naz) * static_cast<std::size_t>(nel) > 2u * rows.size()) {
    fail_at(in.source, in.lines[0],
         "no lattice: the frames use " + std::to_string(naz) + " distinct azimuths and " + std::to_string(nel) +
             " distinct elevations, more than " + std::to_string(rows.size()) +
             " frames can cover; the points are off any lattice" + g.hint);
  }
  return g;
}

/// Step 2: occupancy of the lattice, from the distinct (az, el) pairs only
/// (a scatter of points has as many distinct values as points, and a dense
/// naz × nel table of it would not fit in memory). A point off the lattice
/// shows up as an azimuth (or elevation) value that only a few nodes use.
void check_lattice_occupancy(const Campaign& c, const LatticeGrouping& g, const CampaignRows& in) {
  const int naz = c.n_az(), nel = c.n_el();
  std::vector<std::size_t> first_line_az(static_cast<std::size_t>(naz), SIZE_MAX);
  std::vector<std::size_t> first_line_el(static_cast<std::size_t>(nel), SIZE_MAX);
  std::vector<std::uint64_t> keys(in.rows.size());
  for (std::size_t k = 0; k < in.rows.size(); ++k) {
    keys[k] = static_cast<std::uint64_t>(g.ia_of[k]) * static_cast<std::uint64_t>(nel) + static_cast<std::uint64_t>(g.ie_of[k]);
    auto& fa = first_line_az[static_cast<std::size_t>(g.ia_of[k])];
    auto& fe = first_line_el[static_cast<std::size_t>(g.ie_of[k])];
    fa = std::min(fa, in.lines[k]);
    fe = std::min(fe, in.lines[k]);
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<int> used_az(static_cast<std::size_t>(naz), 0), used_el(static_cast<std::size_t>(nel), 0);
  for (std::uint64_t key : keys) {
    ++used_az[static_cast<std::size_t>(key / static_cast<std::uint64_t>(nel))];
    ++used_el[static_cast<std::size_t>(key % static_cast<std::uint64_t>(nel))];
  }
  for (int a = 0; a < naz; ++a) {
    const int used = used_az[static_cast<std::size_t>(a)];
    if (2 * used < nel || used < 2) {
      fail_at(in.source, first_line_az[static_cast<std::size_t>(a)],
           "point off the lattice: azimuth " + number_text(c.azimuths_deg[static_cast<std::size_t>(a)]) + " deg is used by only " +
               std::to_string(used) + " of " + std::to_string(nel) + " elevations" + g.hint);
    }
  }
  for (int e = 0; e < nel; ++e) {
    const int used = used_el[static_cast<std::size_t>(e)];
    if (2 * used < naz || used < 2) {
      fail_at(in.source, first_line_el[static_cast<std::size_t>(e)],
           "point off the lattice: elevation " + number_text(c.elevations_deg[static_cast<std::size_t>(e)]) +
               " deg is used by only " + std::to_string(used) + " of " + std::to_string(naz) + " azimuths" + g.hint);
    }
  }
}

/// Step 3: the lattice nodes and the frames of each (indexed a·nel + e);
/// refused when a node holds a single frame or fewer than 9 nodes hold any.
std::vector<std::vector<std::size_t>> assign_frames_to_nodes(Campaign& c, const LatticeGrouping& g, const CampaignRows& in) {
  const int naz = c.n_az(), nel = c.n_el();
  // Now naz·nel ≤ 2·(distinct nodes) ≤ 2·rows: the dense table is bounded.
  std::vector<std::vector<std::size_t>> frames_of(static_cast<std::size_t>(naz * nel));
  for (std::size_t k = 0; k < in.rows.size(); ++k) frames_of[static_cast<std::size_t>(g.ia_of[k] * nel + g.ie_of[k])].push_back(k);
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
        n.first_line = in.lines[f.front()];
        ++present;
      }
      if (f.size() == 1) {
        fail_at(in.source, in.lines[f.front()],
             "node (azimuth " + number_text(n.azimuth_deg) + ", elevation " + number_text(n.elevation_deg) +
                 " deg) has a single frame: the robust average and the noise estimate need at least 2 "
                 "frames per node" + g.hint);
      }
    }
  }
  if (present < 9) {
    fail_at(in.source, in.lines[0],
            "too few nodes: " + std::to_string(present) + " lattice nodes hold frames, at least 9 are needed" + g.hint);
  }
  return frames_of;
}

/// Each node's median centroid, the centre of its frames' robust clip.
struct NodeMedians {
  std::vector<double> x, y;
};

/// Step 4: the pooled robust clip scale (σ = 1.4826·MAD over all nodes'
/// deviations from their node's median), into c.clip_sigma_{x,y}_px.
NodeMedians pooled_clip_scale(Campaign& c, std::span<const TurntableRow> rows,
                              const std::vector<std::vector<std::size_t>>& frames_of) {
  NodeMedians med{std::vector<double>(frames_of.size()), std::vector<double>(frames_of.size())};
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
    med.x[n] = median(xs);
    med.y[n] = median(ys);
    for (std::size_t k : frames_of[n]) {
      dev_x.push_back(std::abs(rows[k].x_px - med.x[n]));
      dev_y.push_back(std::abs(rows[k].y_px - med.y[n]));
    }
  }
  c.clip_sigma_x_px = 1.4826 * median(dev_x);
  c.clip_sigma_y_px = 1.4826 * median(dev_y);
  return med;
}

/// Each axis value's mean offset of its frames from the value itself (a
/// rounding residue: the value is their mean), so that a node's measured
/// direction is exactly the lattice value when its frames all carry it.
struct AxisResidues {
  std::vector<double> az, el;
};

/// Step 5: the rounding residue of every azimuth and elevation value.
AxisResidues axis_residues(const Campaign& c, std::span<const TurntableRow> rows, const LatticeGrouping& g) {
  const int naz = c.n_az(), nel = c.n_el();
  AxisResidues r{std::vector<double>(static_cast<std::size_t>(naz), 0.0), std::vector<double>(static_cast<std::size_t>(nel), 0.0)};
  std::vector<int> az_count(static_cast<std::size_t>(naz), 0), el_count(static_cast<std::size_t>(nel), 0);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto a = static_cast<std::size_t>(g.ia_of[k]), e = static_cast<std::size_t>(g.ie_of[k]);
    r.az[a] += rows[k].azimuth_deg - c.azimuths_deg[a];
    r.el[e] += rows[k].elevation_deg - c.elevations_deg[e];
    ++az_count[a];
    ++el_count[e];
  }
  for (int a = 0; a < naz; ++a) r.az[static_cast<std::size_t>(a)] /= az_count[static_cast<std::size_t>(a)];
  for (int e = 0; e < nel; ++e) r.el[static_cast<std::size_t>(e)] /= el_count[static_cast<std::size_t>(e)];
  return r;
}

/// The sum of a node's kept centroids overflowed (frames near 1e308): the
/// mean as the median plus the mean deviation, so the node keeps its
/// (absurd) place and the fit refuses it at its line instead of the node
/// passing as missing.
void overflow_safe_mean(CampaignNode& node, std::span<const TurntableRow> rows, const std::vector<std::size_t>& kept,
                        double med_x, double med_y, std::string_view source) {
  double dx = 0.0, dy = 0.0;
  for (std::size_t k : kept) {
    dx += (rows[k].x_px - med_x) / static_cast<double>(kept.size());
    dy += (rows[k].y_px - med_y) / static_cast<double>(kept.size());
  }
  node.x_px = med_x + dx;
  node.y_px = med_y + dy;
  if (!std::isfinite(node.x_px) || !std::isfinite(node.y_px)) {
    fail_at(source, node.first_line,
         "node (azimuth " + number_text(node.azimuth_deg) + ", elevation " + number_text(node.elevation_deg) +
             " deg): the mean centroid overflows");
  }
}

/// Step 6 for one node: clip its frames about their median (the rejected
/// ones go to c.rejected), then its direction and centroid as the means of
/// the kept frames. Returns the kept frames.
std::vector<std::size_t> average_node(Campaign& c, int a, int e, const CampaignRows& in,
                                      const std::vector<std::size_t>& frames, double med_x, double med_y,
                                      double lim_x, double lim_y, const AxisResidues& residue) {
  const auto& rows = in.rows;
  CampaignNode& node = c.node(a, e);
  double sx = 0.0, sy = 0.0;
  std::vector<std::size_t> kept;
  for (std::size_t k : frames) {
    const double dx = rows[k].x_px - med_x, dy = rows[k].y_px - med_y;
    if (std::abs(dx) > lim_x || std::abs(dy) > lim_y) {
      c.rejected.push_back({in.lines[k], a, e, dx, dy});
      continue;
    }
    kept.push_back(k);
    sx += rows[k].x_px;
    sy += rows[k].y_px;
  }
  node.frames_used = static_cast<int>(kept.size());
  node.present = !kept.empty();
  if (!node.present) return kept;
  // The node's direction is that of its measured angles (the mean over
  // the kept frames), not the lattice value: a turntable logs the angle
  // its encoders read, which scatters about the commanded pose.
  double daz = 0.0, del = 0.0;
  for (std::size_t k : kept) {
    daz += rows[k].azimuth_deg - node.azimuth_deg;
    del += rows[k].elevation_deg - node.elevation_deg;
  }
  node.azimuth_deg += daz / static_cast<double>(kept.size()) - residue.az[static_cast<std::size_t>(a)];
  node.elevation_deg += del / static_cast<double>(kept.size()) - residue.el[static_cast<std::size_t>(e)];
  node.x_px = sx / static_cast<double>(kept.size());
  node.y_px = sy / static_cast<double>(kept.size());
  if (!std::isfinite(node.x_px) || !std::isfinite(node.y_px)) overflow_safe_mean(node, rows, kept, med_x, med_y, in.source);
  return kept;
}

}  // namespace

Campaign build_campaign(std::span<const TurntableRow> rows, std::span<const std::size_t> lines,
                        std::string_view source, const CampaignOptions& opt) {
  if (rows.size() != lines.size()) throw std::invalid_argument("build_campaign: rows and lines differ in size");
  if (rows.empty()) fail_at(source, 0, "no frames");
  Campaign c;
  c.source = std::string(source);
  c.total_frames = rows.size();
  const CampaignRows in{rows, lines, source};
  const LatticeGrouping g = group_lattice_values(c, in, opt);
  check_lattice_occupancy(c, g, in);
  const auto frames_of = assign_frames_to_nodes(c, g, in);
  const NodeMedians med = pooled_clip_scale(c, rows, frames_of);
  // Noise-free data has σ = 0; a floor keeps exact repeats from being rejected.
  const double lim_x = std::max(opt.clip_sigmas * c.clip_sigma_x_px, 1e-9);
  const double lim_y = std::max(opt.clip_sigmas * c.clip_sigma_y_px, 1e-9);
  const AxisResidues residue = axis_residues(c, rows, g);
  // Step 6: every node's clipped mean, and the pooled noise of the kept
  // frames about their node's mean.
  double ss_x = 0.0, ss_y = 0.0;
  std::size_t dof = 0;
  const int naz = c.n_az(), nel = c.n_el();
  for (int a = 0; a < naz; ++a) {
    for (int e = 0; e < nel; ++e) {
      const std::size_t n = static_cast<std::size_t>(a * nel + e);
      const auto kept = average_node(c, a, e, in, frames_of[n], med.x[n], med.y[n], lim_x, lim_y, residue);
      if (kept.empty()) continue;
      const CampaignNode& node = c.node(a, e);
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
    fail_at(source, lines[0], "too few nodes after rejecting outlier frames: " + std::to_string(c.present_count()));
  }
  return c;
}

std::array<std::string_view, 4> turntable_columns(const TurntableFormat& format) {
  std::array<std::string_view, 4> out{};
  for (std::size_t k = 0; k < kColumns.size(); ++k) out[k] = format.columns.in_file(kColumns[k]);
  return out;
}

std::vector<TurntableRow> turntable_rows_of(const CsvColumns& csv, const TurntableFormat& format) {
  std::vector<TurntableRow> rows(csv.rows());
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    rows[r] = {angle_in_degrees(csv.columns[0][r], format.angle_unit), angle_in_degrees(csv.columns[1][r], format.angle_unit),
               csv.columns[2][r], csv.columns[3][r]};
  }
  return rows;
}

void check_angles_in_degrees(std::span<const TurntableRow> rows, std::span<const std::size_t> lines, std::string_view source) {
  double largest = 0.0;
  for (const auto& r : rows) largest = std::max({largest, std::abs(r.azimuth_deg), std::abs(r.elevation_deg)});
  if (!rows.empty() && largest <= kSmallestLatticeHalfSpanDeg) {
    fail_at(source, lines.empty() ? 0 : lines[0],
            "every turntable angle lies within +-" + number_text(kSmallestLatticeHalfSpanDeg) + " deg (the largest is " +
                number_text(largest) +
                " deg): a star tracker's field spans degrees, so these cannot be degrees; radians read as degrees? "
                "give --angle-unit rad (or arcsec)");
  }
}

void read_turntable_rows(const std::filesystem::path& path, std::vector<TurntableRow>& rows,
                         std::vector<std::size_t>& lines, const TurntableFormat& format) {
  const CsvColumns csv = read_numeric_csv(path, turntable_columns(format));
  rows = turntable_rows_of(csv, format);
  lines = csv.line_numbers;
}

Campaign read_campaign_csv(const std::filesystem::path& path, const CampaignOptions& options, const TurntableFormat& format) {
  std::vector<TurntableRow> rows;
  std::vector<std::size_t> lines;
  read_turntable_rows(path, rows, lines, format);
  wrap_turntable_angles(rows, lines, path.string());
  return build_campaign(rows, lines, path.string(), options);
}

Campaign parse_campaign_csv_text(std::string_view text, std::string_view name, const CampaignOptions& options,
                                 const TurntableFormat& format) {
  const CsvColumns csv = read_numeric_csv_text(text, name, turntable_columns(format));
  std::vector<TurntableRow> rows = turntable_rows_of(csv, format);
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

std::vector<TurntablePoint> read_validation_csv(const std::filesystem::path& path, double tol,
                                                const TurntableFormat& format) {
  std::vector<TurntableRow> rows;
  std::vector<std::size_t> lines;
  read_turntable_rows(path, rows, lines, format);
  wrap_turntable_angles(rows, lines, path.string());
  return group_points(rows, lines, tol);
}

}  // namespace starcal::ground
