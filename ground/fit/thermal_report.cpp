#include "starcal/ground/fit/thermal_report.hpp"
#include "starcal/ground/fit/fit_report.hpp"

#include <cstdio>

namespace starcal::ground {

namespace {

nlohmann::json se_or_null(bool has, double v) { return has ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json parameters_json(const ThermalRegression& r) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t k = 0; k < common::kThermalParams; ++k) {
    const bool se = r.has_standard_errors;
    out.push_back({{"name", thermal_param_name(k)},
                   {"value_at_reference", r.value[k]},
                   {"value_standard_error", se_or_null(se, r.value_se[k])},
                   {"d1_per_c", r.d1[k]},
                   {"d1_standard_error", se_or_null(se, r.d1_se[k])},
                   {"d2_per_c2", r.d2[k]},
                   {"d2_standard_error", se_or_null(se && r.order >= 2, r.d2_se[k])}});
  }
  return out;
}

nlohmann::json leave_one_out_json(const ThermalFit& t) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& l : t.leave_one_out) {
    nlohmann::json j = {{"order", l.order}, {"available", l.available}};
    if (!l.available) {
      j["note"] = l.note;
      out.push_back(j);
      continue;
    }
    j["pooled"] = figures_json(l.pooled);
    nlohmann::json per = nlohmann::json::array();
    for (std::size_t i = 0; i < l.per_plateau.size(); ++i) {
      nlohmann::json f = figures_json(l.per_plateau[i]);
      f["temperature_c"] = t.plateaus[i].temperature_c;
      per.push_back(f);
    }
    j["per_plateau"] = per;
    out.push_back(j);
  }
  return out;
}

nlohmann::json plateaus_json(const ThermalFit& t) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < t.plateaus.size(); ++i) {
    const auto& p = t.plateaus[i];
    out.push_back({{"temperature_c", p.temperature_c},
                   {"rows", p.rows},
                   {"nodes", p.nodes},
                   {"files", p.sources},
                   {"reference", i == t.reference},
                   {"intrinsics", {{"f_px", p.intrinsics.f_px}, {"x0_px", p.intrinsics.x0_px}, {"y0_px", p.intrinsics.y0_px}}}});
  }
  return out;
}

/// Outside the plateaus' range [lo_c, hi_c]: the temperature model is
/// extrapolated there (and clamped beyond the margin), so a figure at such a
/// temperature is not one of the calibrated range.
bool outside_calibrated_range(const ThermalFit& t, double temperature_c) {
  return temperature_c < t.model.thermal->lo_c || temperature_c > t.model.thermal->hi_c;
}

nlohmann::json by_temperature_json(const ThermalFit& t, bool thermal) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& b : t.by_temperature) {
    nlohmann::json f = figures_json(thermal ? b.zone_thermal : b.zone);
    f["temperature_c"] = b.temperature_c;
    f["outside_calibrated_range"] = outside_calibrated_range(t, b.temperature_c);
    out.push_back(f);
  }
  return out;
}

std::size_t validation_points_outside(const ThermalFit& t) {
  std::size_t n = 0;
  for (double temp : t.validation_temperature_c) n += outside_calibrated_range(t, temp) ? 1u : 0u;
  return n;
}

}  // namespace

std::string thermal_param_name(std::size_t k) {
  namespace thp = common::thp;
  if (k == thp::kF) return "f_px";
  if (k == thp::kX0) return "x0_px";
  if (k == thp::kY0) return "y0_px";
  return (k < thp::kRy ? "rx" : "ry") + std::to_string(k < thp::kRy ? k - thp::kRx : k - thp::kRy);
}

void add_thermal_report(nlohmann::json& j, const ThermalFit& t, const CalibrationFit& reference) {
  const MethodResult& z = t.zone_thermal;
  nlohmann::json v = figures_json(z.validation);
  v["kind"] = reference.validation_kind;
  v["by_temperature"] = by_temperature_json(t, true);
  j["methods"]["zone_thermal"] = {{"description", z.description}, {"train", figures_json(z.train)}, {"validation", v}};
  j["methods"]["zone"]["validation"]["by_temperature"] = by_temperature_json(t, false);
  const common::ThermalModel& m = *t.model.thermal;
  const CalibrationModel& tm = t.model;
  j["thermal"] = {
      {"model",
       "p(T) = p(T_ref) + d1 (T - T_ref) + d2 (T - T_ref)^2 for f, x0, y0 and the polynomial's rx0..rx8, ry0..ry8 "
       "(d2 = 0 for order 1); the zone cells are those of T_ref"},
      {"reference_c", m.reference_c},
      {"lo_c", m.lo_c},
      {"hi_c", m.hi_c},
      {"margin_c", common::kThermalMarginC},
      {"validation_points_outside_range", validation_points_outside(t)},
      {"order", m.order},
      {"order_chosen_by", t.order_note},
      {"plateaus", plateaus_json(t)},
      {"parameters", parameters_json(t.regression)},
      {"standard_errors_note",
       t.regression.has_standard_errors
           ? "from the regression residuals: sqrt(s^2 diag((X^T X)^-1)), s^2 = SSR / (plateaus - coefficients)"
           : "null: as many plateaus as coefficients, the regression passes through every plateau and has no residual"},
      {"leave_one_plateau_out", leave_one_out_json(t)},
      {"leave_one_plateau_out_rule",
       "each plateau's nodes corrected with f, x0, y0 and the polynomial of the regression over the other plateaus "
       "(no zone cells), under the reference plateau's alignment"},
      {"alignment_note",
       "one alignment, the reference plateau's: every plateau's f, x0, y0 and polynomial are fitted under it and in its "
       "polynomial normalisation, so that the coefficients are comparable"},
      {"table",
       {{"intrinsics", {{"f_px", tm.intrinsics.f_px}, {"x0_px", tm.intrinsics.x0_px}, {"y0_px", tm.intrinsics.y0_px}}},
        {"note", "the table holds the model at T_ref and the zone cells refitted against it on the reference plateau's "
                 "nodes; the report's intrinsics and alignment_rad are the table's, its mesh, core and methods.zone "
                 "the reference plateau's own fit (pre_correction_fit)"}}}};
  if (tm.scurve) {
    j["thermal"]["alignment_note"] =
        "one alignment, the reference plateau's on S-curve-corrected nodes: every plateau's f, x0, y0 and polynomial "
        "are fitted under it and in its polynomial normalisation, so that the coefficients are comparable";
    j["thermal"]["scurve_note"] =
        "the S-curve (section scurve) is fitted on the reference plateau's campaign and removed from every plateau's "
        "nodes and every validation point before the plateau fits, the regression and the zone cells: the pixel-phase "
        "bias follows the PSF, which the temperature model does not change";
    j["table"]["contents"] = "zone division + temperature model + S-curve";
    return;
  }
  j["table"]["contents"] = "zone division + temperature model";
}

std::string thermal_summary_text(const ThermalFit& t) {
  char b[384];
  std::string o;
  std::snprintf(b, sizeof b, "temperature model: %zu plateaus, order %d, reference %.2f degC\n", t.plateaus.size(),
                static_cast<int>(t.model.thermal->order), t.model.thermal->reference_c);
  o += b;
  for (const auto& f : t.by_temperature) {
    if (!f.zone_thermal.has_3sigma()) continue;
    std::snprintf(b, sizeof b,
                  "  %7.2f degC: zone_thermal %.2f / %.2f (max %.2f / %.2f), single table %.2f / %.2f (max %.2f / %.2f) "
                  "(3 sigma, arcsec)%s\n",
                  f.temperature_c, f.zone_thermal.x_3sigma_arcsec, f.zone_thermal.y_3sigma_arcsec,
                  f.zone_thermal.x_max_arcsec, f.zone_thermal.y_max_arcsec, f.zone.x_3sigma_arcsec,
                  f.zone.y_3sigma_arcsec, f.zone.x_max_arcsec, f.zone.y_max_arcsec,
                  outside_calibrated_range(t, f.temperature_c) ? ", outside the calibrated range" : "");
    o += b;
  }
  if (const std::size_t n = validation_points_outside(t); n > 0) {
    std::snprintf(b, sizeof b, "  %zu of %zu validation points lie outside the calibrated range %.2f..%.2f degC\n", n,
                  t.validation_temperature_c.size(), t.model.thermal->lo_c, t.model.thermal->hi_c);
    o += b;
  }
  return o;
}

}  // namespace starcal::ground
