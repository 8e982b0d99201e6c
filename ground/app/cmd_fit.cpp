// starcal fit CAMPAIGN.csv [--validation V.csv] --table OUT.bin --report OUT.json
//   [--scalar f64|f32|fixed] [--core-deg D] [--stars N] [--plots DIR]
// The paper's calibration end to end (SPEC §3): see starcal/ground/fit_command.hpp.
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "starcal/ground/fit/fit_command.hpp"

namespace {

struct FitArgs {
  std::string campaign, validation, table, report, plots, scalar = "f64", scurve_scan;
  double core_deg = 3.0;
  int stars = 18;
  int width = 1024, height = 1024;
};

starcal::app::Registration reg{[](CLI::App& app) {
  auto a = std::make_shared<FitArgs>();
  auto* sub = app.add_subcommand("fit", "Fit a turntable campaign: alignment, pinhole, polynomial, zone mesh; write table, report, plots");
  sub->add_option("campaign", a->campaign, "campaign CSV (azimuth_deg,elevation_deg,x_px,y_px; one row per frame)")->required();
  sub->add_option("--validation", a->validation, "validation CSV (same columns); without it: leave-one-node-out cross-validation");
  sub->add_option("--table", a->table, "output packed coefficient table")->required();
  sub->add_option("--scurve-scan", a->scurve_scan,
                  "sub-pixel scan CSV (same columns): fit the pixel-phase (S-curve) bias, remove it from every centroid "
                  "before the polynomial and zone fits; the table is then zone + S-curve");
  sub->add_option("--report", a->report, "output report JSON")->required();
  sub->add_option("--scalar", a->scalar, "table scalar: f64, f32 or fixed")->check(CLI::IsMember({"f64", "f32", "fixed"}))->capture_default_str();
  sub->add_option("--core-deg", a->core_deg, "half-width of the core field for the pinhole fit, degrees")->capture_default_str();
  sub->add_option("--stars", a->stars, "stars per attitude for the attitude estimate")->capture_default_str();
  sub->add_option("--plots", a->plots, "plot folder (default: <report without .json>-plots)");
  sub->add_option("--detector-width", a->width, "detector width, px")->capture_default_str();
  sub->add_option("--detector-height", a->height, "detector height, px")->capture_default_str();
  sub->callback([a] {
    starcal::ground::FitCommandOptions o;
    o.campaign = a->campaign;
    o.validation = a->validation;
    o.table = a->table;
    o.report = a->report;
    o.plots = a->plots;
    o.scurve_scan = a->scurve_scan;
    o.scalar = a->scalar;
    o.fit.core_half_deg = a->core_deg;
    o.fit.stars = a->stars;
    o.fit.detector_width_px = a->width;
    o.fit.detector_height_px = a->height;
    if (!(a->core_deg > 0.0)) throw starcal::app::CommandError("fit: --core-deg must be positive");
    if (a->stars < 1) throw starcal::app::CommandError("fit: --stars must be at least 1");
    const auto r = starcal::ground::run_fit_command(o);
    std::cout << r.summary;
    std::cout << "wrote " << a->table << ", " << a->report << " and " << (r.written.size() - 2) << " plots\n";
  });
}};

}  // namespace
