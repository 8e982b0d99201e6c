// starcal evaluate --table T.bin VALIDATION.csv [--fit-report FIT.json] [--report R.json] [--plots DIR]
//   [--columns azimuth_deg=AZ,...] [--angle-unit deg|rad|arcsec] [--node-tolerance-deg D] [--plateau-width-c W]
// An existing table scored on new turntable points: see starcal/ground/fit/table_scoring.hpp.
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "turntable_format_option.hpp"
#include "starcal/ground/fit/table_scoring.hpp"

void starcal::app::add_evaluate_command(CLI::App& app) {
  struct Args {
    std::string table, validation, fit_report, report, plots, columns, angle_unit = "deg";
    double node_tolerance_deg = 0.0;
    double plateau_width_c = starcal::ground::kPlateauSpreadC;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("evaluate", "Score an existing table on new turntable points (the fit report's validation figures)");
  sub->add_option("--table", a->table, "packed coefficient table")->required();
  sub->add_option("validation", a->validation,
                  "validation CSV (azimuth_deg,elevation_deg,x_px,y_px; temperature_c for a table with a temperature model)")
      ->required();
  sub->add_option("--fit-report", a->fit_report,
                  "the table's fit report: its alignment_rad is used (the table holds no alignment); without it the "
                  "alignment is solved on the validation points (best rotation) and the report says so");
  sub->add_option("--report", a->report, "output report JSON (the fit report's validation keys)");
  sub->add_option("--plots", a->plots, "plot folder: evaluate-residuals.svg and .csv (the error at every point)");
  starcal::app::add_turntable_format_options(sub, a->columns, a->angle_unit);
  sub->add_option("--node-tolerance-deg", a->node_tolerance_deg,
                  "rows whose azimuths (elevations) agree within this are one point (default as fit)")
      ->check(starcal::app::finite_in(0.0, 90.0, true));
  sub->add_option("--plateau-width-c", a->plateau_width_c, "largest temperature spread of one plateau, degC")
      ->check(starcal::app::finite_in(0.0, starcal::ground::kPlateauGapC, true))
      ->capture_default_str();
  sub->callback([a] {
    starcal::ground::EvaluateOptions o;
    o.table = a->table;
    o.validation = a->validation;
    o.fit_report = a->fit_report;
    o.report = a->report;
    o.plots = a->plots;
    o.format = starcal::app::turntable_format(a->columns, a->angle_unit);
    o.campaign_options.angle_tolerance_deg = a->node_tolerance_deg;
    o.plateau_width_c = a->plateau_width_c;
    o.command_line = starcal::app::invocation();
    const auto r = starcal::ground::run_evaluate_command(o);
    std::cout << r.summary;
    if (!a->report.empty()) std::cout << "wrote " << a->report << "\n";
  });
}
