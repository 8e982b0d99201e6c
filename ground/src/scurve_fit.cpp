#include "starcal/ground/scurve_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "starcal/ground/geometry.hpp"
#include "starcal/ground/interior_orientation.hpp"

namespace starcal::ground {

namespace {

[[noreturn]] void refuse(const Scan& scan, std::size_t line, const std::string& reason) {
  throw std::runtime_error(scan.source + ":" + std::to_string(line) + ": " + reason + "; nothing written");
}

std::string fmt(double v, const char* f = "%.4g") {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// One averaged scan position as the least-squares problem sees it.
struct Obs {
  int site = 0;
  double x = 0.0, y = 0.0;    ///< measured
  double rho2 = 0.0;          ///< of the measured point
  double tx = 0.0, ty = 0.0;  ///< ideal, relative to the site's mean ideal (trend coordinates)
  double rx = 0.0, ry = 0.0;  ///< ideal − measured
  int fold = 0;
};

struct Layout {
  int bins = 0;
  bool slope = false;
  int sites = 0;
  int table() const { return slope ? 2 * bins : bins; }
  int unknowns() const { return table() + 3 * sites; }
};

/// Design row of one observation on one axis: table weights, then the trend.
void design_row(const Layout& L, const Obs& o, int axis, Eigen::Ref<Eigen::RowVectorXd> row) {
  row.setZero();
  const double a = axis == 0 ? o.x : o.y;
  const double p = a - std::floor(a);
  const double t = p * L.bins;
  int k = static_cast<int>(t);
  if (k >= L.bins) k = L.bins - 1;
  const double u = t - k;
  const int k1 = (k + 1) % L.bins;
  row(k) += 1.0 - u;
  row(k1) += u;
  if (L.slope) {
    row(L.bins + k) += (1.0 - u) * o.rho2;
    row(L.bins + k1) += u * o.rho2;
  }
  const int c = L.table() + 3 * o.site;
  row(c) = 1.0;
  row(c + 1) = o.tx;
  row(c + 2) = o.ty;
}

struct AxisSolution {
  Eigen::VectorXd x;          ///< all unknowns
  Eigen::MatrixXd covariance; ///< of the unknowns (formal)
  double rss = 0.0;
  std::size_t n = 0;
};

/// Penalised, constrained least squares on one axis over the observations
/// with `use(o)`. Returns false when the system is singular.
template <class Use>
bool solve_axis(const Layout& L, const std::vector<Obs>& obs, int axis, double smoothness, Use use, AxisSolution& out) {
  const int p = L.unknowns();
  const int constraints = L.slope ? 2 : 1;
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(p);
  Eigen::RowVectorXd row(p);
  std::size_t n = 0;
  for (const auto& o : obs) {
    if (!use(o)) continue;
    design_row(L, o, axis, row);
    N.noalias() += row.transpose() * row;
    rhs.noalias() += row.transpose() * (axis == 0 ? o.rx : o.ry);
    ++n;
  }
  // Second differences of the periodic table (base, and slope when fitted).
  for (int part = 0; part < (L.slope ? 2 : 1); ++part) {
    const int off = part * L.bins;
    for (int m = 0; m < L.bins; ++m) {
      row.setZero();
      row(off + (m + L.bins - 1) % L.bins) += 1.0;
      row(off + m) -= 2.0;
      row(off + (m + 1) % L.bins) += 1.0;
      N.noalias() += smoothness * row.transpose() * row;
    }
  }
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(p + constraints, p + constraints);
  K.topLeftCorner(p, p) = N;
  for (int c = 0; c < constraints; ++c) {
    for (int m = 0; m < L.bins; ++m) {
      K(p + c, c * L.bins + m) = 1.0;
      K(c * L.bins + m, p + c) = 1.0;
    }
  }
  Eigen::VectorXd b = Eigen::VectorXd::Zero(p + constraints);
  b.head(p) = rhs;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  lu.setThreshold(1e-12);
  if (!lu.isInvertible()) return false;
  const Eigen::MatrixXd Kinv = lu.inverse();
  out.x = (Kinv * b).head(p);
  out.n = n;
  out.rss = 0.0;
  for (const auto& o : obs) {
    if (!use(o)) continue;
    design_row(L, o, axis, row);
    const double e = (axis == 0 ? o.rx : o.ry) - row.dot(out.x);
    out.rss += e * e;
  }
  const double dof = static_cast<double>(n) - (p - constraints);
  const double sigma2 = dof > 0 ? out.rss / dof : 0.0;
  out.covariance = sigma2 * Kinv.topLeftCorner(p, p);
  return out.x.allFinite();
}

double correction_at(const Layout& L, const Eigen::VectorXd& x, double a, double rho2) {
  const double p = a - std::floor(a);
  const double t = p * L.bins;
  int k = static_cast<int>(t);
  if (k >= L.bins) k = L.bins - 1;
  const double u = t - k;
  const int k1 = (k + 1) % L.bins;
  double tk = x(k), tk1 = x(k1);
  if (L.slope) {
    tk += x(L.bins + k) * rho2;
    tk1 += x(L.bins + k1) * rho2;
  }
  return (1.0 - u) * tk + u * tk1;
}

/// Deterministic fold of a position: a hash, so that held-out positions are
/// spread over both phases rather than whole rows of the scan.
int fold_of(std::size_t site, std::size_t index, int folds) {
  std::uint64_t z = (site * 0x9E3779B97F4A7C15ull) ^ (index + 0x632BE59BD9B4E019ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return static_cast<int>((z ^ (z >> 31)) % static_cast<std::uint64_t>(folds));
}

InteriorOrientationFit core_fit(const Campaign& c, const FitOptions& opt) {
  const CoreSelection core = select_core(c, opt.core_half_deg);
  std::vector<PinholeObservation> obs;
  for (int k : core.node_indices) {
    const auto& n = c.nodes[static_cast<std::size_t>(k)];
    obs.push_back({n.azimuth_deg * kDegToRad, n.elevation_deg * kDegToRad, n.x_px, n.y_px});
  }
  InteriorOrientationFit io = fit_interior_orientation(obs);
  if (!io.converged) {
    throw std::runtime_error(c.source + ":0: the pinhole/alignment fit on S-curve-corrected nodes did not converge (" +
                             io.lm_status_text + "); nothing written");
  }
  return io;
}

common::ScurveModel to_model(const Layout& L, const Eigen::VectorXd& x, const Eigen::VectorXd& y, double cx, double cy,
                             double inv_radius2) {
  common::ScurveModel m;
  m.bins = static_cast<std::uint16_t>(L.bins);
  m.centre_x_px = cx;
  m.centre_y_px = cy;
  m.inv_radius2 = inv_radius2;
  for (int k = 0; k < L.bins; ++k) {
    const auto i = static_cast<std::size_t>(k);
    m.x_base[i] = x(k);
    m.y_base[i] = y(k);
    m.x_slope[i] = L.slope ? x(L.bins + k) : 0.0;
    m.y_slope[i] = L.slope ? y(L.bins + k) : 0.0;
  }
  return m;
}

/// Largest difference of two models' corrections over the phase at rho2 = 0 and 1.
double model_change(const common::ScurveModel& a, const common::ScurveModel& b) {
  double d = 0.0;
  for (int k = 0; k < 256; ++k) {
    const double p = (k + 0.5) / 256.0;
    for (double rho2 : {0.0, 1.0}) {
      d = std::max(d, std::abs(common::scurve_axis_correction(a.x_base, a.x_slope, a.bins, p, rho2) -
                               common::scurve_axis_correction(b.x_base, b.x_slope, b.bins, p, rho2)));
      d = std::max(d, std::abs(common::scurve_axis_correction(a.y_base, a.y_slope, a.bins, p, rho2) -
                               common::scurve_axis_correction(b.y_base, b.y_slope, b.bins, p, rho2)));
    }
  }
  return d;
}

}  // namespace

Campaign scurve_corrected(const Campaign& campaign, const common::ScurveModel& model) {
  Campaign c = campaign;
  for (auto& n : c.nodes) {
    if (n.present) common::scurve_apply(model, n.x_px, n.y_px, n.x_px, n.y_px);
  }
  return c;
}

std::vector<TurntablePoint> scurve_corrected(const std::vector<TurntablePoint>& points, const common::ScurveModel& model) {
  std::vector<TurntablePoint> out = points;
  for (auto& p : out) common::scurve_apply(model, p.x_px, p.y_px, p.x_px, p.y_px);
  return out;
}

ScurveFit fit_scurve(const Campaign& campaign, const Scan& scan, const FitOptions& opt, const ScurveFitOptions& so) {
  if (scan.sites.empty()) refuse(scan, 0, "the scan holds no site");
  if (so.folds < 2) throw std::invalid_argument("fit_scurve: at least 2 folds");
  const double w = opt.detector_width_px, h = opt.detector_height_px;
  for (const auto& site : scan.sites) {
    for (const auto& p : site.points) {
      if (!(p.x_px >= -0.5 && p.x_px < w - 0.5 && p.y_px >= -0.5 && p.y_px < h - 0.5)) {
        refuse(scan, p.line, "scan centroid (" + fmt(p.x_px, "%.3f") + ", " + fmt(p.y_px, "%.3f") + ") lies off the " +
                                 std::to_string(opt.detector_width_px) + "x" + std::to_string(opt.detector_height_px) +
                                 " detector");
      }
    }
    if (static_cast<int>(site.points.size()) < so.min_positions) {
      refuse(scan, site.first_line,
             "the scan cannot determine the S-curve: the site at azimuth " + fmt(site.azimuth_deg) + ", elevation " +
                 fmt(site.elevation_deg) + " deg has " + std::to_string(site.points.size()) + " positions, at least " +
                 std::to_string(so.min_positions) + " are needed");
    }
  }
  const double hx = (w - 1.0) / 2.0, hy = (h - 1.0) / 2.0;
  const double inv_radius2 = 1.0 / (hx * hx + hy * hy);
  ScurveFit fit;
  fit.smoothness = so.smoothness;
  fit.folds = so.folds;
  Campaign corrected = campaign;
  InteriorOrientationFit io = core_fit(corrected, opt);
  std::vector<ScurveSiteFigures> figs(scan.sites.size());
  bool have_model = false;
  for (int round = 1; round <= so.max_rounds; ++round) {
    // Observations from this round's alignment and interior orientation.
    std::vector<Obs> obs;
    const Eigen::Matrix3d A = alignment_matrix(io.alignment);
    double rho2_min = std::numeric_limits<double>::infinity(), rho2_max = -rho2_min;
    for (std::size_t s = 0; s < scan.sites.size(); ++s) {
      const auto& site = scan.sites[s];
      std::vector<Eigen::Vector2d> ideal;
      Eigen::Vector2d mean_ideal = Eigen::Vector2d::Zero(), mean_meas = Eigen::Vector2d::Zero();
      Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
      for (const auto& p : site.points) {
        const Eigen::Vector3d v = A * turntable_direction(p.azimuth_deg * kDegToRad, p.elevation_deg * kDegToRad);
        const Eigen::Vector2d q = v.z() > 0 ? pinhole_project(io.intrinsics, v) : Eigen::Vector2d::Constant(1e300);
        if (!(q.x() >= -0.5 - 1.0 && q.x() < w + 0.5 && q.y() >= -1.5 && q.y() < h + 0.5)) {
          refuse(scan, p.line, "scan position (azimuth " + fmt(p.azimuth_deg) + ", elevation " + fmt(p.elevation_deg) +
                                   " deg) lies off the detector by the campaign's alignment and interior orientation");
        }
        ideal.push_back(q);
        mean_ideal += q;
        mean_meas += Eigen::Vector2d(p.x_px, p.y_px);
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
      const double count = static_cast<double>(site.points.size());
      mean_ideal /= count;
      mean_meas /= count;
      auto& f = figs[s];
      f.azimuth_deg = site.azimuth_deg;
      f.elevation_deg = site.elevation_deg;
      f.x_px = mean_meas.x();
      f.y_px = mean_meas.y();
      f.positions = site.points.size();
      f.first_line = site.first_line;
      f.span_x_px = hi.x() - lo.x();
      f.span_y_px = hi.y() - lo.y();
      if (f.span_x_px < so.min_span_px || f.span_y_px < so.min_span_px) {
        refuse(scan, site.first_line,
               "the scan cannot determine the S-curve: the site at azimuth " + fmt(site.azimuth_deg) + ", elevation " +
                   fmt(site.elevation_deg) + " deg spans " + fmt(f.span_x_px, "%.3f") + " x " + fmt(f.span_y_px, "%.3f") +
                   " px; the S-curve repeats every pixel, so each site must span at least " + fmt(so.min_span_px) +
                   " px on both axes (e.g. 12 steps of 1/12 px)");
      }
      const double dx0 = mean_meas.x() - io.intrinsics.x0_px, dy0 = mean_meas.y() - io.intrinsics.y0_px;
      f.rho2 = (dx0 * dx0 + dy0 * dy0) * inv_radius2;
      rho2_min = std::min(rho2_min, f.rho2);
      rho2_max = std::max(rho2_max, f.rho2);
      for (std::size_t k = 0; k < site.points.size(); ++k) {
        const auto& p = site.points[k];
        Obs o;
        o.site = static_cast<int>(s);
        o.x = p.x_px;
        o.y = p.y_px;
        const double dx = p.x_px - io.intrinsics.x0_px, dy = p.y_px - io.intrinsics.y0_px;
        o.rho2 = (dx * dx + dy * dy) * inv_radius2;
        o.tx = ideal[k].x() - mean_ideal.x();
        o.ty = ideal[k].y() - mean_ideal.y();
        o.rx = ideal[k].x() - p.x_px;
        o.ry = ideal[k].y() - p.y_px;
        o.fold = fold_of(s, k, so.folds);
        obs.push_back(o);
      }
    }
    const bool slope = rho2_max - rho2_min >= so.min_rho2_spread;
    // Bins by held-out positions.
    fit.candidates.clear();
    int best_bins = 0;
    double best = std::numeric_limits<double>::infinity();
    for (int bins : so.bin_candidates) {
      if (bins < common::kScurveMinBins || bins > common::kScurveMaxBins) continue;
      const Layout L{bins, slope, static_cast<int>(scan.sites.size())};
      double ss = 0.0;
      std::size_t n = 0;
      bool ok = true;
      for (int fold = 0; fold < so.folds && ok; ++fold) {
        for (int axis = 0; axis < 2 && ok; ++axis) {
          AxisSolution sol;
          ok = solve_axis(L, obs, axis, so.smoothness, [&](const Obs& o) { return o.fold != fold; }, sol);
          if (!ok) break;
          Eigen::RowVectorXd row(L.unknowns());
          for (const auto& o : obs) {
            if (o.fold != fold) continue;
            design_row(L, o, axis, row);
            const double e = (axis == 0 ? o.rx : o.ry) - row.dot(sol.x);
            ss += e * e;
            ++n;
          }
        }
      }
      if (!ok || n == 0) continue;
      const double rms = std::sqrt(ss / static_cast<double>(n));
      fit.candidates.push_back({bins, rms});
      if (rms < best) {
        best = rms;
        best_bins = bins;
      }
    }
    if (best_bins == 0) {
      refuse(scan, scan.sites.front().first_line,
             "the scan cannot determine the S-curve: the least-squares problem is singular for every table size");
    }
    const Layout L{best_bins, slope, static_cast<int>(scan.sites.size())};
    AxisSolution sx, sy;
    const auto all = [](const Obs&) { return true; };
    if (!solve_axis(L, obs, 0, so.smoothness, all, sx) || !solve_axis(L, obs, 1, so.smoothness, all, sy)) {
      refuse(scan, scan.sites.front().first_line, "the scan cannot determine the S-curve: the least-squares problem is singular");
    }
    const common::ScurveModel model = to_model(L, sx.x, sy.x, io.intrinsics.x0_px, io.intrinsics.y0_px, inv_radius2);
    fit.last_change_px = have_model ? model_change(model, fit.model) : std::numeric_limits<double>::infinity();
    fit.model = model;
    have_model = true;
    fit.field_dependence = slope;
    fit.held_out_rms_px = best;
    fit.rounds = round;
    fit.positions = obs.size();
    fit.residual_rms_x_px = std::sqrt(sx.rss / static_cast<double>(obs.size()));
    fit.residual_rms_y_px = std::sqrt(sy.rss / static_cast<double>(obs.size()));
    const int tb = L.table();
    fit.se_x_base.assign(static_cast<std::size_t>(L.bins), 0.0);
    fit.se_y_base = fit.se_x_base;
    fit.se_x_slope = fit.se_x_base;
    fit.se_y_slope = fit.se_x_base;
    for (int k = 0; k < L.bins; ++k) {
      const auto i = static_cast<std::size_t>(k);
      fit.se_x_base[i] = std::sqrt(std::max(0.0, sx.covariance(k, k)));
      fit.se_y_base[i] = std::sqrt(std::max(0.0, sy.covariance(k, k)));
      if (slope) {
        fit.se_x_slope[i] = std::sqrt(std::max(0.0, sx.covariance(L.bins + k, L.bins + k)));
        fit.se_y_slope[i] = std::sqrt(std::max(0.0, sy.covariance(L.bins + k, L.bins + k)));
      }
    }
    // Per-site figures.
    for (std::size_t s = 0; s < figs.size(); ++s) {
      auto& f = figs[s];
      double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300, ssx = 0.0, ssy = 0.0;
      std::size_t n = 0;
      Eigen::RowVectorXd row(L.unknowns());
      for (const auto& o : obs) {
        if (o.site != static_cast<int>(s)) continue;
        const double cx = correction_at(L, sx.x, o.x, o.rho2), cy = correction_at(L, sy.x, o.y, o.rho2);
        lo_x = std::min(lo_x, cx);
        hi_x = std::max(hi_x, cx);
        lo_y = std::min(lo_y, cy);
        hi_y = std::max(hi_y, cy);
        design_row(L, o, 0, row);
        ssx += (o.rx - row.dot(sx.x)) * (o.rx - row.dot(sx.x));
        design_row(L, o, 1, row);
        ssy += (o.ry - row.dot(sy.x)) * (o.ry - row.dot(sy.x));
        ++n;
      }
      f.amplitude_x_px = 0.5 * (hi_x - lo_x);
      f.amplitude_y_px = 0.5 * (hi_y - lo_y);
      f.residual_rms_x_px = std::sqrt(ssx / static_cast<double>(n));
      f.residual_rms_y_px = std::sqrt(ssy / static_cast<double>(n));
      // Standard error of the correction at the bins, at this site's rho2.
      double vx = 0.0, vy = 0.0;
      Eigen::VectorXd g = Eigen::VectorXd::Zero(tb);
      for (int k = 0; k < L.bins; ++k) {
        g.setZero();
        g(k) = 1.0;
        if (slope) g(L.bins + k) = f.rho2;
        vx += g.dot(sx.covariance.topLeftCorner(tb, tb) * g);
        vy += g.dot(sy.covariance.topLeftCorner(tb, tb) * g);
      }
      f.correction_se_x_px = std::sqrt(std::max(0.0, vx / L.bins));
      f.correction_se_y_px = std::sqrt(std::max(0.0, vy / L.bins));
    }
    if (fit.residual_rms_x_px > so.max_residual_rms_px || fit.residual_rms_y_px > so.max_residual_rms_px) {
      refuse(scan, scan.sites.front().first_line,
             "the scan residuals (rms " + fmt(fit.residual_rms_x_px, "%.3f") + " / " + fmt(fit.residual_rms_y_px, "%.3f") +
                 " px after each site's affine trend and the S-curve) are not a pixel-phase bias: is the scan from "
                 "this sensor and turntable?");
    }
    fit.intrinsics = io.intrinsics;
    fit.alignment = io.alignment;
    if (fit.last_change_px < so.convergence_px) break;
    // Next round: the alignment and interior orientation from corrected nodes.
    corrected = scurve_corrected(campaign, fit.model);
    io = core_fit(corrected, opt);
  }
  fit.sites = figs;
  return fit;
}

AxisFigures true_frame_figures(const CalibrationFit& fit, std::span<const TurntableRow> measured,
                               std::span<const Eigen::Vector3d> true_direction, const common::ScurveModel* scurve) {
  if (measured.size() != true_direction.size()) throw std::invalid_argument("true_frame_figures: sizes differ");
  const DistortionModel* zone = fit.fitted("zone");
  if (zone == nullptr) throw std::invalid_argument("true_frame_figures: the fit has no zone model");
  std::vector<Eigen::Vector3d> computed;
  for (const auto& r : measured) {
    double x = r.x_px, y = r.y_px;
    if (scurve != nullptr) common::scurve_apply(*scurve, x, y, x, y);
    const Eigen::Vector2d d = zone->correction(x, y);
    computed.push_back(star_vector(fit.interior.intrinsics, x + d.x(), y + d.y()));
  }
  const Eigen::Matrix3d R = best_rotation(computed, true_direction);
  std::vector<Eigen::Vector2d> err;
  for (std::size_t k = 0; k < computed.size(); ++k) err.push_back(angle_error(true_direction[k], R * computed[k]));
  return three_sigma(err);
}

ScurveCompensation compensate_scurve(const Campaign& campaign, const Scan& scan,
                                     const std::vector<TurntablePoint>* validation, const FitOptions& fit_options,
                                     const ScurveFitOptions& options) {
  ScurveCompensation out;
  out.scurve = fit_scurve(campaign, scan, fit_options, options);
  const Campaign corrected = scurve_corrected(campaign, out.scurve.model);
  FitOptions o = fit_options;
  o.methods = {"polynomial", "zone"};
  std::vector<TurntablePoint> corrected_validation;
  if (validation != nullptr) corrected_validation = scurve_corrected(*validation, out.scurve.model);
  out.corrected = fit_calibration(corrected, validation != nullptr ? &corrected_validation : nullptr, o);
  out.corrected.model.scurve = out.scurve.model;
  const MethodResult* zone = out.corrected.method("zone");
  if (zone == nullptr) throw std::logic_error("compensate_scurve: the zone model is not registered");
  out.zone_scurve = *zone;
  out.zone_scurve.name = "zone_scurve";
  out.zone_scurve.description =
      "zone division on centroids with the pixel-phase (S-curve) correction from the sub-pixel scan removed first "
      "(beyond the paper)";
  return out;
}

}  // namespace starcal::ground
