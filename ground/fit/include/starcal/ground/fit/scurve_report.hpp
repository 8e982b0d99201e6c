// The report's pixel-phase (S-curve) parts: the `scurve` section (model,
// table size chosen by held-out scan positions, sites, per-site amplitude,
// residuals, standard errors) and `methods.zone_scurve`.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "starcal/ground/fit/scurve_fit.hpp"

namespace starcal::ground {

/// Adds methods.zone_scurve (same keys as the other methods) and the scurve
/// section to a fit report; the table section then says what it holds.
void add_scurve_report(nlohmann::json& report, const ScurveCompensation& c, const std::string& scan_path);

/// Lines for the human summary of `fit`.
std::string scurve_summary_text(const ScurveCompensation& c);

}  // namespace starcal::ground
