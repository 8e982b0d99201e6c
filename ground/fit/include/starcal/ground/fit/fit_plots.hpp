// The plots of `fit --plots DIR`, each an SVG (io/svg_plot.hpp) with its data
// as a CSV of the same name beside it (docs/conventions.md, "Plot data"):
// the residual field before correction, the residuals of every model (and of
// the written table after its S-curve, or per temperature plateau under its
// temperature model), the boundary jump, the S-curve of each scan site
// (measured against fitted) and the temperature law of each parameter.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "starcal/ground/core/scurve_scan.hpp"
#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/fit/scurve_fit.hpp"
#include "starcal/ground/fit/thermal_fit.hpp"

namespace starcal::ground {

/// File name → file text. The plots of every fit, fit_plots() (declared in
/// fit_report.hpp), are made here too.
using PlotFiles = std::map<std::string, std::string>;

/// A 3σ pair with its max beside it: "0.52 / 0.61 (max 0.90 / 1.02)", or "n/a".
std::string figures_with_max_text(const AxisFigures& f);

/// Vector plots draw the 95th-percentile arrow at this fraction of the zone
/// mesh's node spacing (the scale is a 1-2-5 number, printed on the plot).
inline constexpr double kArrowSpacingFraction = 0.5;

/// What one residual plot shows: angle errors (radians, the paper's eqs.
/// 11-12) at points of the detector, drawn as pixel arrows over `model`'s mesh.
struct ResidualPlotInput {
  std::string name;   ///< file base name ("<name>.svg", "<name>.csv")
  std::string title;
  std::string figures_note;  ///< the 3σ line (with max) printed under the title
  std::string legend;        ///< what an arrow is
  const CalibrationModel* model = nullptr;  ///< mesh, detector size, f (px per radian)
  std::vector<EvalPoint> points;
  std::vector<Eigen::Vector2d> errors_rad;  ///< one per point
};
/// The arrow scale it uses (drawn px per px of error): arrow_scale() of the
/// arrows against kArrowSpacingFraction of the mesh spacing.
double residual_arrow_scale(const ResidualPlotInput& in);
void add_residual_plot(PlotFiles& out, const ResidualPlotInput& in);

/// With a sub-pixel scan: "scurve-site-<k>" (k from 1, the scan's site
/// order) per site: the measured bias at each scan position against the
/// fitted S-curve at the site; with `table_residuals` (the table is zone +
/// S-curve), also "zone_scurve-residuals".
void add_scurve_plots(PlotFiles& out, const ScurveCompensation& c, const Scan& scan, bool table_residuals);

/// With a temperature model: "thermal-<parameter>" per parameter (its
/// per-plateau values, standard-error bars and the fitted law) and
/// "zone_thermal-residuals-<T>C" per validation plateau (the table's errors
/// at each point's own temperature). `reference`: the reference plateau's
/// fit (its validation points; `fit` moves it out of `t`).
void add_thermal_plots(PlotFiles& out, const ThermalFit& t, const CalibrationFit& reference);

/// The file-name form of a temperature with `decimals` decimals: "20",
/// "minus10", "22.5" (a value that rounds to zero has no sign).
std::string temperature_tag(double temperature_c, int decimals = 0);

}  // namespace starcal::ground
