#include "starcal/ground/fit/scurve_report.hpp"
#include "starcal/ground/fit/fit_report.hpp"

#include <cmath>
#include <cstdio>

namespace starcal::ground {

namespace {

nlohmann::json table_values(const std::array<double, common::kScurveMaxBins>& v, int bins) {
  return std::vector<double>(v.begin(), v.begin() + bins);
}

/// scurve.sites: each scan site's place, span and figures.
nlohmann::json sites_json(const std::vector<ScurveSiteFigures>& figures) {
  nlohmann::json sites = nlohmann::json::array();
  for (const auto& f : figures) {
    sites.push_back({{"azimuth_deg", f.azimuth_deg}, {"elevation_deg", f.elevation_deg}, {"x_px", f.x_px},
                     {"y_px", f.y_px}, {"rho2", f.rho2}, {"positions", f.positions}, {"first_line", f.first_line},
                     {"span_px", {{"x", f.span_x_px}, {"y", f.span_y_px}}},
                     {"amplitude_px", {{"x", f.amplitude_x_px}, {"y", f.amplitude_y_px}}},
                     {"residual_rms_px", {{"x", f.residual_rms_x_px}, {"y", f.residual_rms_y_px}}},
                     {"correction_standard_error_px", {{"x", f.correction_se_x_px}, {"y", f.correction_se_y_px}}}});
  }
  return sites;
}

/// scurve.centre_candidates: the principal point and the fitted centre with
/// their held-out figures (empty when the centre was not evaluated).
nlohmann::json centre_candidates_json(const ScurveCentreFigures& ce) {
  nlohmann::json centre_candidates = nlohmann::json::array();
  if (ce.candidates_evaluated) {
    centre_candidates.push_back({{"centre", "principal_point"},
                                 {"x_px", ce.principal_x_px},
                                 {"y_px", ce.principal_y_px},
                                 {"held_out_rms_px", ce.held_out_rms_principal_px}});
    centre_candidates.push_back({{"centre", "fitted"},
                                 {"x_px", ce.fitted_x_px},
                                 {"y_px", ce.fitted_y_px},
                                 {"standard_error_px", {{"x", ce.fitted_se_x_px}, {"y", ce.fitted_se_y_px}}},
                                 {"held_out_rms_px", ce.held_out_rms_fitted_px}});
  }
  return centre_candidates;
}

/// scurve.corrected_fit: the core fit and figures on S-curve-corrected nodes.
nlohmann::json corrected_fit_json(const CalibrationFit& cf) {
  const MethodResult* poly = cf.method("polynomial");
  return {{"intrinsics", {{"f_px", cf.interior.intrinsics.f_px}, {"x0_px", cf.interior.intrinsics.x0_px}, {"y0_px", cf.interior.intrinsics.y0_px}}},
          {"alignment_rad", {{"phi1", cf.interior.alignment.phi1}, {"phi2", cf.interior.alignment.phi2}, {"phi3", cf.interior.alignment.phi3}}},
          {"core_rms_px", cf.interior.rms_px},
          {"polynomial_validation", poly != nullptr ? figures_json(poly->validation) : nlohmann::json(nullptr)},
          {"boundary_jump_3sigma_arcsec", cf.jump.three_sigma_arcsec},
          {"note", "the polynomial and zone mesh of the table are fitted on S-curve-corrected nodes; this core fit's "
                   "alignment is the report's alignment_rad (and without a temperature model its intrinsics the report's "
                   "intrinsics); the fit before the S-curve is removed is pre_correction_fit"}};
}

}  // namespace

void add_scurve_report(nlohmann::json& j, const ScurveCompensation& c, const std::string& scan_path) {
  const ScurveFit& s = c.scurve;
  const CalibrationFit& cf = c.corrected;
  nlohmann::json v = figures_json(c.zone_scurve.validation);
  v["kind"] = cf.validation_kind;
  j["methods"]["zone_scurve"] = {{"description", c.zone_scurve.description},
                                 {"train", figures_json(c.zone_scurve.train)},
                                 {"validation", v}};
  const common::ScurveModel& m = s.model;
  nlohmann::json candidates = nlohmann::json::array();
  for (const auto& k : s.candidates) candidates.push_back({{"harmonics", k.harmonics}, {"held_out_rms_px", k.held_out_rms_px}});
  const ScurveCentreFigures& ce = s.centre;
  const nlohmann::json centre_se = ce.fitted ? nlohmann::json{{"x", ce.fitted_se_x_px}, {"y", ce.fitted_se_y_px}}
                                             : nlohmann::json(nullptr);
  j["scurve"] = {
      {"scan", scan_path},
      {"model",
       "per axis a periodic linear-interpolation table over the measured sub-pixel phase, value = base + slope * rho2, "
       "rho2 = ((x - centre_x)^2 + (y - centre_y)^2) * inv_radius2 (centre: fitted to the scan or the principal "
       "point); the correction is added to the measured centroid "
       "before the polynomial and zone terms"},
      {"fit",
       "linear least squares per axis of (ideal - measured) at every averaged scan position: a shape of the measured "
       "phase (a ramp in the centred phase, whose jump falls in the measured-phase gap at the half pixel, plus "
       "harmonics; with field dependence the same times rho2) and an affine trend per site (offset fitted, gradient "
       "from the campaign's zone model at the site), then the shape tabulated into the bins; rounds of (remove the "
       "S-curve from the nodes, refit alignment and interior orientation on the core, refit the S-curve)"},
      {"bins", m.bins},
      {"harmonics_chosen_by",
       "held-out scan data: " + std::to_string(s.folds) +
           "-fold over strips of 1/24 px of measured phase (each axis), the smallest held-out rms"},
      {"bins_chosen_by", "the fewest bins whose table reproduces the fitted shape at every scan position to 0.001 px rms"},
      {"tabulation_rms_px", s.tabulation_rms_px},
      {"phase_slope_px_per_px", s.phase_slope_px_per_px},
      {"candidates", candidates},
      {"held_out_rms_px", s.held_out_rms_px},
      {"harmonics", s.harmonics},
      {"field_dependence", s.field_dependence},
      {"centre_px", {{"x", m.centre_x_px}, {"y", m.centre_y_px}}},
      {"centre_fitted", ce.fitted},
      {"centre_standard_error_px", centre_se},
      {"centre_chosen_by", "held-out scan data (the same folds, the centre refitted on each fold's training part): the "
                           "fitted centre when it lowers the held-out rms and lies on the detector, else the principal "
                           "point; here: " + ce.reason},
      {"centre_candidates", centre_candidates_json(ce)},
      {"inv_radius2_per_px2", m.inv_radius2},
      {"x_base_px", table_values(m.x_base, m.bins)},
      {"x_slope_px", table_values(m.x_slope, m.bins)},
      {"y_base_px", table_values(m.y_base, m.bins)},
      {"y_slope_px", table_values(m.y_slope, m.bins)},
      {"standard_errors",
       {{"x_base_px", s.se_x_base}, {"x_slope_px", s.se_x_slope}, {"y_base_px", s.se_y_base}, {"y_slope_px", s.se_y_slope},
        {"definition", "sqrt(diag) of the table values' covariance: the tabulation applied to sigma^2 (A^T A)^-1, sigma^2 = SSR/(n - p)"}}},
      {"positions", s.positions},
      {"residual_rms_px", {{"x", s.residual_rms_x_px}, {"y", s.residual_rms_y_px}}},
      {"sites", sites_json(s.sites)},
      {"rounds", s.rounds},
      {"last_change_px", s.last_change_px},
      {"corrected_fit", corrected_fit_json(cf)}};
  j["table"]["contents"] = "zone division + S-curve (fitted on S-curve-corrected nodes)";
}

std::string scurve_summary_text(const ScurveCompensation& c) {
  const ScurveFit& s = c.scurve;
  char b[512];
  std::string o;
  std::snprintf(b, sizeof b, "S-curve from %zu scan sites (%zu positions): %d bins (held-out rms %.4f px), %s, %d rounds\n",
                s.sites.size(), s.positions, s.model.bins, s.held_out_rms_px,
                s.field_dependence ? "shape linear in rho2" : "one shape for the field", s.rounds);
  o += b;
  const ScurveCentreFigures& ce = s.centre;
  if (ce.fitted) {
    std::snprintf(b, sizeof b,
                  "  centre of the field dependence fitted: (%.1f, %.1f) +- (%.1f, %.1f) px (held-out rms %.5f px; "
                  "%.5f px about the principal point (%.1f, %.1f))\n",
                  ce.x_px, ce.y_px, ce.fitted_se_x_px, ce.fitted_se_y_px, ce.held_out_rms_fitted_px,
                  ce.held_out_rms_principal_px, ce.principal_x_px, ce.principal_y_px);
  } else {
    std::snprintf(b, sizeof b, "  centre of the field dependence: the principal point (%.1f, %.1f) px (%s)\n", ce.x_px,
                  ce.y_px, ce.reason.c_str());
  }
  o += b;
  for (const auto& f : s.sites) {
    std::snprintf(b, sizeof b, "  site az %7.3f el %7.3f deg: amplitude %.4f / %.4f px, residual rms %.4f / %.4f px\n",
                  f.azimuth_deg, f.elevation_deg, f.amplitude_x_px, f.amplitude_y_px, f.residual_rms_x_px,
                  f.residual_rms_y_px);
    o += b;
  }
  return o;
}

}  // namespace starcal::ground
