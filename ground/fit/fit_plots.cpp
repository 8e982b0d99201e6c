#include "starcal/ground/fit/fit_plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include <Eigen/Dense>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/fit/fit_report.hpp"
#include "starcal/ground/fit/thermal_report.hpp"
#include "starcal/ground/io/svg_plot.hpp"

namespace starcal::ground {

std::string figures_with_max_text(const AxisFigures& f) {
  if (!f.has_3sigma()) return "n/a";
  char b[128];
  std::snprintf(b, sizeof b, "%.2f / %.2f (max %.2f / %.2f)", f.x_3sigma_arcsec, f.y_3sigma_arcsec, f.x_max_arcsec,
                f.y_max_arcsec);
  return b;
}

std::string temperature_tag(double t, int decimals) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*f", std::clamp(decimals, 0, 6), std::abs(t));
  const bool zero = std::strspn(b, "0.") == std::strlen(b);
  return (t < 0 && !zero ? "minus" : "") + std::string(b);
}

namespace {

std::string csv_num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string fmt(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

void mesh_lines(SvgPlot& p, const ZoneMesh& m) {
  for (int j = 0; j < m.ny; ++j) {
    for (int i = 0; i < m.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * m.nx + i);
      const std::size_t below = k + static_cast<std::size_t>(m.nx);
      if (i + 1 < m.nx) p.line(m.node_x[k], m.node_y[k], m.node_x[k + 1], m.node_y[k + 1], "#ddd");
      if (j + 1 < m.ny) p.line(m.node_x[k], m.node_y[k], m.node_x[below], m.node_y[below], "#ddd");
    }
  }
}

/// The mean distance between neighbouring mesh nodes (px); without a mesh,
/// an eighth of the detector width.
double mesh_spacing_px(const CalibrationModel& model) {
  const ZoneMesh& m = model.mesh;
  double sum = 0.0;
  std::size_t n = 0;
  for (int j = 0; j < m.ny; ++j) {
    for (int i = 0; i + 1 < m.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * m.nx + i);
      sum += std::hypot(m.node_x[k + 1] - m.node_x[k], m.node_y[k + 1] - m.node_y[k]);
      ++n;
    }
  }
  return n > 0 && sum > 0.0 ? sum / static_cast<double>(n) : model.detector_width_px / 8.0;
}

/// The legend's scale arrow: a round length in arcsec near the 95th
/// percentile of the arrows (so that it is drawn at most as long as they
/// are), with its length in pixels.
void scale_legend(SvgPlot& p, const std::vector<double>& lengths_px, double f_px, double scale) {
  const double p95_arcsec = quantile(lengths_px, 0.95) / f_px * kArcsecPerRad;
  const double arcsec = round_down_125(p95_arcsec > 0.0 ? p95_arcsec : 1.0);
  const double px = arcsec / kArcsecPerRad * f_px;
  char b[96];
  std::snprintf(b, sizeof b, "%g arcsec (%.3g px) at x%g", arcsec, px, scale);
  p.legend_arrow(px * scale, b);
}

// The residual field Δ = ideal − actual at the nodes, before any correction:
// what every model is fitted to.
void distortion_plot(const CalibrationFit& fit, PlotFiles& out) {
  const double w = fit.model.detector_width_px, h = fit.model.detector_height_px;
  std::vector<double> lengths;
  for (const auto& n : fit.field.nodes) {
    if (n.present) lengths.push_back(std::hypot(n.dx_px, n.dy_px));
  }
  const double scale = arrow_scale(lengths, kArrowSpacingFraction * mesh_spacing_px(fit.model));
  const double dmax = lengths.empty() ? 0.0 : *std::max_element(lengths.begin(), lengths.end());
  SvgPlot p(760, 770, "distortion before correction: residual of the pinhole fit at the nodes");
  char b[200];
  std::snprintf(b, sizeof b, "arrows = ideal - measured centroid (the correction to add), px x %g; 95th percentile %.3f px, max %.3f px",
                scale, quantile(lengths, 0.95), dmax);
  p.note(b);
  p.set_axes(-0.5, w - 0.5, -0.5, h - 0.5, "x (px)", "y (px, down)", true);
  mesh_lines(p, fit.model.mesh);
  std::string csv = "azimuth_deg,elevation_deg,x_px,y_px,dx_px,dy_px\n";
  for (const auto& n : fit.field.nodes) {
    if (!n.present) continue;
    p.dot(n.x_px, n.y_px, 1.5, "#888");
    p.arrow(n.x_px, n.y_px, n.dx_px * scale, n.dy_px * scale, "#bf5f1f");
    csv += csv_num(n.azimuth_deg) + "," + csv_num(n.elevation_deg) + "," + csv_num(n.x_px) + "," + csv_num(n.y_px) + "," +
           csv_num(n.dx_px) + "," + csv_num(n.dy_px) + "\n";
  }
  p.legend("node residual (x" + fmt("%g", scale) + ")", "#bf5f1f");
  p.legend("node mesh", "#ddd");
  p.legend("node (measured centroid)", "#888");
  scale_legend(p, lengths, fit.interior.intrinsics.f_px, scale);
  out["distortion.svg"] = p.str();
  out["distortion.csv"] = csv;
}

void boundary_jump_plot(const CalibrationFit& fit, PlotFiles& out) {
  const auto& s = fit.jump.samples;
  double ymax = 0.0;
  for (const auto& q : s) ymax = std::max(ymax, q.jump_arcsec);
  SvgPlot p(900, 420, "boundary jump along interior cell edges (cf. the paper's Fig. 4)");
  char b[200];
  std::snprintf(b, sizeof b, "3 x RMS = %.4f arcsec (paper: 0.144), max %.4f arcsec, %zu edges", fit.jump.three_sigma_arcsec,
                fit.jump.max_arcsec, fit.jump.edges);
  p.note(b);
  p.set_axes(0, static_cast<double>(std::max<std::size_t>(s.size(), 1)), 0, ymax > 0 ? ymax * 1.1 : 1.0,
             "edge sample (edges in order: vertical, then horizontal)", "jump (arcsec)");
  std::vector<std::pair<double, double>> line;
  for (std::size_t k = 0; k < s.size(); ++k) line.emplace_back(static_cast<double>(k), s[k].jump_arcsec);
  p.polyline(line, "#bf1f1f", 0.8);
  p.line(0, fit.jump.three_sigma_arcsec, static_cast<double>(s.size()), fit.jump.three_sigma_arcsec, "#1f5fbf", 1.0);
  p.legend("jump at sample", "#bf1f1f");
  p.legend("3 x RMS (max " + fmt("%.4f", fit.jump.max_arcsec) + " arcsec)", "#1f5fbf");
  out["boundary-jump.svg"] = p.str();
  std::string csv = "sample,edge,x_px,y_px,jump_arcsec\n";
  for (std::size_t k = 0; k < s.size(); ++k) {
    csv += std::to_string(k) + "," + std::to_string(s[k].edge) + "," + csv_num(s[k].x_px) + "," + csv_num(s[k].y_px) + "," +
           csv_num(s[k].jump_arcsec) + "\n";
  }
  out["boundary-jump.csv"] = csv;
}

/// The pixel arrow of an angle error: ΔLy moves along x, ΔLx along y (times f).
Eigen::Vector2d error_px(const Eigen::Vector2d& e_rad, double f_px) { return {-e_rad.y() * f_px, -e_rad.x() * f_px}; }

}  // namespace

double residual_arrow_scale(const ResidualPlotInput& in) {
  std::vector<double> lengths;
  for (const auto& e : in.errors_rad) lengths.push_back(error_px(e, in.model->intrinsics.f_px).norm());
  return arrow_scale(lengths, kArrowSpacingFraction * mesh_spacing_px(*in.model));
}

void add_residual_plot(PlotFiles& out, const ResidualPlotInput& in) {
  const CalibrationModel& model = *in.model;
  const double w = model.detector_width_px, h = model.detector_height_px, f = model.intrinsics.f_px;
  const double scale = residual_arrow_scale(in);
  SvgPlot p(760, 770, in.title);
  p.note(in.figures_note);
  p.note("arrows = error in px x " + fmt("%g", scale) + " (the 95th percentile arrow at most " +
         fmt("%g", kArrowSpacingFraction) + " of the mesh spacing)");
  p.set_axes(-0.5, w - 0.5, -0.5, h - 0.5, "x (px)", "y (px, down)", true);
  const auto& m = model.mesh;
  mesh_lines(p, m);
  for (std::size_t k = 0; k < m.node_x.size(); ++k) {
    const bool synth = k < m.node_synthesized.size() && m.node_synthesized[k] != 0;
    p.dot(m.node_x[k], m.node_y[k], synth ? 3.5 : 1.5, synth ? "#d00" : "#888");
  }
  std::string csv = "azimuth_deg,elevation_deg,x_px,y_px,error_x_arcsec,error_y_arcsec,error_x_px,error_y_px\n";
  std::vector<double> lengths;
  for (std::size_t k = 0; k < in.points.size() && k < in.errors_rad.size(); ++k) {
    const EvalPoint& q = in.points[k];
    const Eigen::Vector2d e = error_px(in.errors_rad[k], f);
    lengths.push_back(e.norm());
    p.arrow(q.x_px, q.y_px, e.x() * scale, e.y() * scale, "#1f5fbf");
    csv += csv_num(q.azimuth_deg) + "," + csv_num(q.elevation_deg) + "," + csv_num(q.x_px) + "," + csv_num(q.y_px) + "," +
           csv_num(in.errors_rad[k].x() * kArcsecPerRad) + "," + csv_num(in.errors_rad[k].y() * kArcsecPerRad) + "," +
           csv_num(e.x()) + "," + csv_num(e.y()) + "\n";
  }
  p.legend(in.legend + " (x" + fmt("%g", scale) + ")", "#1f5fbf");
  p.legend("node mesh", "#ddd");
  p.legend("node", "#888");
  p.legend("synthesised node", "#d00");
  scale_legend(p, lengths, f, scale);
  out[in.name + ".svg"] = p.str();
  out[in.name + ".csv"] = csv;
}

std::map<std::string, std::string> fit_plots(const CalibrationFit& fit) {
  PlotFiles out;
  distortion_plot(fit, out);
  for (const auto& mr : fit.methods) {
    if (fit.fitted(mr.name) == nullptr) continue;
    ResidualPlotInput in;
    in.name = mr.name + "-residuals";
    in.title = "residual error after the " + mr.name + " correction (" + fit.validation_kind + ")";
    in.figures_note = "3 sigma x/y: train " + figures_with_max_text(mr.train) + "\", validation " +
                      figures_with_max_text(mr.validation) + "\"";
    in.legend = fit.validation_kind == "validation_set" ? "validation point error" : "cross-validated node error";
    // The geometry the errors were taken under: the fit's core (whose f
    // turns them into pixels) and its mesh.
    CalibrationModel geometry = fit.model;
    geometry.intrinsics = fit.interior.intrinsics;
    in.model = &geometry;
    in.points = fit.validation_points;
    in.errors_rad = mr.validation_errors;
    add_residual_plot(out, in);
  }
  boundary_jump_plot(fit, out);
  return out;
}

namespace {

/// One scan site's measured bias against the fitted S-curve: at each
/// position, ideal − measured (ideal from the last round's alignment and
/// interior orientation) less the site's affine trend, the trend fitted by
/// least squares to what the S-curve leaves (ideal − measured − correction)
/// over the site, so that the dots scatter about the curve by exactly the
/// fit's residual.
void scurve_site_plot(PlotFiles& out, const ScurveFit& s, const ScanSite& site, std::size_t index) {
  const common::ScurveModel& m = s.model;
  const Eigen::Matrix3d A = alignment_matrix(s.alignment);
  const auto n = static_cast<Eigen::Index>(site.points.size());
  Eigen::MatrixXd X(n, 3);
  Eigen::MatrixXd R(n, 2), C(n, 2);
  Eigen::Vector2d mean_ideal = Eigen::Vector2d::Zero(), mean_meas = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> ideal;
  for (const auto& q : site.points) {
    const Eigen::Vector3d v = A * turntable_direction(q.azimuth_deg * kDegToRad, q.elevation_deg * kDegToRad);
    ideal.push_back(pinhole_project(s.intrinsics, v));
    mean_ideal += ideal.back();
    mean_meas += Eigen::Vector2d(q.x_px, q.y_px);
  }
  mean_ideal /= static_cast<double>(std::max<Eigen::Index>(n, 1));
  mean_meas /= static_cast<double>(std::max<Eigen::Index>(n, 1));
  const auto rho2_at = [&](double x, double y) {
    return ((x - m.centre_x_px) * (x - m.centre_x_px) + (y - m.centre_y_px) * (y - m.centre_y_px)) * m.inv_radius2;
  };
  for (Eigen::Index k = 0; k < n; ++k) {
    const ScanPoint& q = site.points[static_cast<std::size_t>(k)];
    const Eigen::Vector2d& id = ideal[static_cast<std::size_t>(k)];
    X.row(k) << 1.0, id.x() - mean_ideal.x(), id.y() - mean_ideal.y();
    R.row(k) << id.x() - q.x_px, id.y() - q.y_px;
    const double rho2 = rho2_at(q.x_px, q.y_px);
    C.row(k) << common::scurve_axis_correction(m.x_base, m.x_slope, m.bins, q.x_px, rho2),
        common::scurve_axis_correction(m.y_base, m.y_slope, m.bins, q.y_px, rho2);
  }
  const Eigen::MatrixXd trend = X * X.colPivHouseholderQr().solve(R - C);
  const Eigen::MatrixXd bias = R - trend;
  const double site_rho2 = rho2_at(mean_meas.x(), mean_meas.y());
  double lo = 0.0, hi = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    lo = std::min({lo, bias(k, 0), bias(k, 1), C(k, 0), C(k, 1)});
    hi = std::max({hi, bias(k, 0), bias(k, 1), C(k, 0), C(k, 1)});
  }
  const double pad = 0.1 * std::max(hi - lo, 1e-4);
  SvgPlot p(760, 460, "S-curve at scan site " + std::to_string(index) + " (azimuth " + fmt("%.4g", site.azimuth_deg) +
                          ", elevation " + fmt("%.4g", site.elevation_deg) + " deg): measured against fitted");
  const ScurveSiteFigures* fig = index - 1 < s.sites.size() ? &s.sites[index - 1] : nullptr;
  if (fig != nullptr) {
    char b[200];
    std::snprintf(b, sizeof b, "residual rms x/y %.4f / %.4f px after trend + S-curve; fitted amplitude %.4f / %.4f px; %zu positions",
                  fig->residual_rms_x_px, fig->residual_rms_y_px, fig->amplitude_x_px, fig->amplitude_y_px, fig->positions);
    p.note(b);
  }
  p.note("dots: ideal - measured less the site's affine trend; lines: the table's S-curve at the site's rho2 = " +
         fmt("%.3f", site_rho2));
  p.set_axes(0.0, 1.0, lo - pad, hi + pad, "measured sub-pixel phase (x phase for x, y phase for y)", "bias (px)");
  std::vector<std::pair<double, double>> cx, cy;
  for (int k = 0; k <= 400; ++k) {
    const double ph = k / 400.0;
    cx.emplace_back(ph, common::scurve_axis_correction(m.x_base, m.x_slope, m.bins, ph, site_rho2));
    cy.emplace_back(ph, common::scurve_axis_correction(m.y_base, m.y_slope, m.bins, ph, site_rho2));
  }
  p.polyline(cx, "#1f5fbf", 1.5);
  p.polyline(cy, "#bf1f1f", 1.5);
  std::string csv = "line,azimuth_deg,elevation_deg,x_px,y_px,phase_x,phase_y,measured_bias_x_px,measured_bias_y_px,"
                    "fitted_x_px,fitted_y_px\n";
  for (Eigen::Index k = 0; k < n; ++k) {
    const ScanPoint& q = site.points[static_cast<std::size_t>(k)];
    const double phx = q.x_px - std::floor(q.x_px), phy = q.y_px - std::floor(q.y_px);
    p.dot(phx, bias(k, 0), 2.0, "#5f9fef");
    p.dot(phy, bias(k, 1), 2.0, "#ef7f7f");
    csv += std::to_string(q.line) + "," + csv_num(q.azimuth_deg) + "," + csv_num(q.elevation_deg) + "," + csv_num(q.x_px) +
           "," + csv_num(q.y_px) + "," + csv_num(phx) + "," + csv_num(phy) + "," + csv_num(bias(k, 0)) + "," +
           csv_num(bias(k, 1)) + "," + csv_num(C(k, 0)) + "," + csv_num(C(k, 1)) + "\n";
  }
  p.legend("x: measured", "#5f9fef");
  p.legend("x: fitted S-curve", "#1f5fbf");
  p.legend("y: measured", "#ef7f7f");
  p.legend("y: fitted S-curve", "#bf1f1f");
  const std::string name = "scurve-site-" + std::to_string(index);
  out[name + ".svg"] = p.str();
  out[name + ".csv"] = csv;
}

/// One parameter's temperature law: the plateaus' values with bars of ± the
/// law's residual standard error (the scatter of one plateau's value about
/// it, when the plateaus over-determine the law), and the fitted polynomial.
void thermal_parameter_plot(PlotFiles& out, const ThermalFit& t, std::size_t k) {
  const ThermalRegression& r = t.regression;
  const double t_ref = t.model.thermal ? t.model.thermal->reference_c : t.plateaus[t.reference].temperature_c;
  const auto law = [&](double temp) {
    const double d = temp - t_ref;
    return r.value[k] + r.d1[k] * d + r.d2[k] * d * d;
  };
  const std::size_t n = t.plateaus.size();
  double ssr = 0.0, max_residual = 0.0;
  for (const auto& p : t.plateaus) {
    ssr += std::pow(p.params[k] - law(p.temperature_c), 2);
    max_residual = std::max(max_residual, std::abs(p.params[k] - law(p.temperature_c)));
  }
  const std::size_t cols = static_cast<std::size_t>(r.order) + 1;
  const bool bars = r.has_standard_errors && n > cols;
  const double se = bars ? std::sqrt(ssr / static_cast<double>(n - cols)) : 0.0;
  double t_lo = t.plateaus.front().temperature_c, t_hi = t_lo, v_lo = 1e300, v_hi = -1e300;
  for (const auto& p : t.plateaus) {
    t_lo = std::min(t_lo, p.temperature_c);
    t_hi = std::max(t_hi, p.temperature_c);
    v_lo = std::min({v_lo, p.params[k] - se, law(p.temperature_c)});
    v_hi = std::max({v_hi, p.params[k] + se, law(p.temperature_c)});
  }
  const double t_pad = 0.08 * std::max(t_hi - t_lo, 1.0);
  std::vector<std::pair<double, double>> curve;
  for (int j = 0; j <= 100; ++j) {
    const double temp = t_lo - t_pad + (t_hi - t_lo + 2 * t_pad) * j / 100.0;
    curve.emplace_back(temp, law(temp));
    v_lo = std::min(v_lo, curve.back().second);
    v_hi = std::max(v_hi, curve.back().second);
  }
  const double v_pad = 0.1 * std::max(v_hi - v_lo, 1e-12 * std::max(1.0, std::abs(v_hi)));
  const std::string name = thermal_param_name(k);
  SvgPlot p(640, 420, "temperature law of " + name + " (order " + std::to_string(r.order) + ")");
  char b[240];
  const auto term = [&](double c, const char* power) {
    return std::string(c < 0 ? " - " : " + ") + fmt("%.6g", std::abs(c)) + " (T - " + fmt("%g", t_ref) + ")" + power;
  };
  const std::string law_text = term(r.d1[k], "") + (r.order >= 2 ? term(r.d2[k], "^2") : std::string());
  std::snprintf(b, sizeof b, "%s(T) = %.9g%s; per-plateau standard error %s (largest residual %s)", name.c_str(),
                r.value[k], law_text.c_str(),
                bars ? fmt("%.3g", se).c_str() : "n/a (as many plateaus as coefficients)", fmt("%.3g", max_residual).c_str());
  p.note(b);
  if (r.has_standard_errors) {
    std::snprintf(b, sizeof b, "standard errors of the law: value %.3g, d1 %.3g per degC", r.value_se[k], r.d1_se[k]);
    p.note(b + (r.order >= 2 ? ", d2 " + fmt("%.3g", r.d2_se[k]) + " per degC^2" : std::string()));
  }
  p.set_axes(t_lo - t_pad, t_hi + t_pad, v_lo - v_pad, v_hi + v_pad, "temperature (degC)", name);
  p.polyline(curve, "#1f5fbf", 1.5);
  std::string csv = "temperature_c,value,law_value,residual,standard_error\n";
  for (const auto& q : t.plateaus) {
    if (bars) {
      const double cap = 0.01 * (t_hi - t_lo + 2 * t_pad);
      p.line(q.temperature_c, q.params[k] - se, q.temperature_c, q.params[k] + se, "#444", 1.0);
      p.line(q.temperature_c - cap, q.params[k] - se, q.temperature_c + cap, q.params[k] - se, "#444", 1.0);
      p.line(q.temperature_c - cap, q.params[k] + se, q.temperature_c + cap, q.params[k] + se, "#444", 1.0);
    }
    p.dot(q.temperature_c, q.params[k], 3.5, "#bf1f1f");
    csv += csv_num(q.temperature_c) + "," + csv_num(q.params[k]) + "," + csv_num(law(q.temperature_c)) + "," +
           csv_num(q.params[k] - law(q.temperature_c)) + "," + (bars ? csv_num(se) : std::string()) + "\n";
  }
  p.legend("plateau value", "#bf1f1f");
  p.legend("+- standard error", "#444");
  p.legend("fitted law", "#1f5fbf");
  out["thermal-" + name + ".svg"] = p.str();
  out["thermal-" + name + ".csv"] = csv;
}

}  // namespace

void add_scurve_plots(PlotFiles& out, const ScurveCompensation& c, const Scan& scan, bool table_residuals) {
  for (std::size_t s = 0; s < scan.sites.size(); ++s) scurve_site_plot(out, c.scurve, scan.sites[s], s + 1);
  if (!table_residuals) return;
  const CalibrationFit& fit = c.corrected;
  ResidualPlotInput in;
  in.name = "zone_scurve-residuals";
  in.title = "residual error of the written table: zone after the S-curve (" + fit.validation_kind + ")";
  in.figures_note = "3 sigma x/y: train " + figures_with_max_text(c.zone_scurve.train) + "\", validation " +
                    figures_with_max_text(c.zone_scurve.validation) + "\"";
  in.legend = fit.validation_kind == "validation_set" ? "validation point error" : "cross-validated node error";
  CalibrationModel geometry = fit.model;
  geometry.intrinsics = fit.interior.intrinsics;
  in.model = &geometry;
  in.points = fit.validation_points;
  in.errors_rad = c.zone_scurve.validation_errors;
  add_residual_plot(out, in);
}

void add_thermal_plots(PlotFiles& out, const ThermalFit& t, const CalibrationFit& reference) {
  if (t.plateaus.empty()) return;
  for (std::size_t k = 0; k < common::kThermalParams; ++k) thermal_parameter_plot(out, t, k);
  const MethodResult& z = t.zone_thermal;
  const std::vector<EvalPoint>& pts = reference.validation_points;
  // Whole degrees name the plateaus (they are degrees apart), more decimals
  // only when two would share a name.
  int decimals = 0;
  for (; decimals < 6; ++decimals) {
    std::set<std::string> tags;
    for (const TemperatureFigures& tf : t.by_temperature) tags.insert(temperature_tag(tf.temperature_c, decimals));
    if (tags.size() == t.by_temperature.size()) break;
  }
  for (const TemperatureFigures& tf : t.by_temperature) {
    ResidualPlotInput in;
    in.name = "zone_thermal-residuals-" + temperature_tag(tf.temperature_c, decimals) + "C";
    in.title = "residual error of the written table (temperature model) at " + fmt("%.4g", tf.temperature_c) + " degC";
    in.figures_note = "3 sigma x/y at this plateau: zone_thermal " + figures_with_max_text(tf.zone_thermal) +
                      "\", zone (one plateau) " + figures_with_max_text(tf.zone) + "\"";
    in.legend = "validation point error";
    in.model = &t.model;
    for (std::size_t k = 0; k < pts.size() && k < z.validation_errors.size() && k < t.validation_plateau_c.size(); ++k) {
      if (t.validation_plateau_c[k] != tf.temperature_c) continue;
      in.points.push_back(pts[k]);
      in.errors_rad.push_back(z.validation_errors[k]);
    }
    add_residual_plot(out, in);
  }
}

}  // namespace starcal::ground
