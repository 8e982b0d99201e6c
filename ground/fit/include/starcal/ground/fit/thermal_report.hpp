// The report's temperature-model parts: the `thermal` section (plateaus,
// order, coefficients with standard errors, leave-one-plateau-out) and
// `methods.zone_thermal`, with figures per validation temperature beside
// those of the single reference-plateau table (`methods.zone`).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "starcal/ground/fit/thermal_fit.hpp"

namespace starcal::ground {

/// `reference` is the reference plateau's own fit (what fit_report_json was given).
void add_thermal_report(nlohmann::json& report, const ThermalFit& t, const CalibrationFit& reference);

/// Lines for the human summary of `fit`.
std::string thermal_summary_text(const ThermalFit& t);

/// Name of temperature-model parameter k in reports: f_px, x0_px, y0_px, rx0..rx8, ry0..ry8.
std::string thermal_param_name(std::size_t k);

}  // namespace starcal::ground
