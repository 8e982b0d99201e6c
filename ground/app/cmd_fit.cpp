// starcal fit CAMPAIGN.csv [CAMPAIGN.csv ...] [--validation V.csv] --table OUT.bin --report OUT.json
//   [--scalar f64|f32|fixed] [--core-deg D] [--stars N] [--plots DIR]
//   [--columns azimuth_deg=AZ,...] [--angle-unit deg|rad|arcsec] [--node-tolerance-deg D] [--plateau-width-c W]
// The paper's calibration end to end: see starcal/ground/fit/fit_command.hpp.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "scalar_option.hpp"
#include "progress.hpp"
#include "starcal/common/table_header.hpp"
#include "turntable_format_option.hpp"
#include "starcal/ground/fit/fit_command.hpp"
#include "starcal/ground/table/table_report.hpp"

namespace {

struct FitArgs {
  std::vector<std::string> campaigns;
  std::string validation, table, report, plots, scalar = "f64", scurve_scan;
  double core_deg = 3.0;
  int stars = 18;
  int width = 1024, height = 1024;
  std::string methods, export_opencv;
  int opencv_model = 0;  ///< 0: chosen by the held-out figure
  std::string columns, angle_unit = "deg";
  double node_tolerance_deg = 0.0;  ///< 0: derived from the lattice spacing
  double plateau_width_c = starcal::ground::kPlateauSpreadC;
  bool quiet = false;
  bool star_sigma = false;
};

std::vector<std::string> split_methods(const std::string& list) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t comma = list.find(',', start);
    if (comma == std::string::npos) comma = list.size();
    std::string name = list.substr(start, comma - start);
    while (!name.empty() && name.front() == ' ') name.erase(name.begin());
    while (!name.empty() && name.back() == ' ') name.pop_back();
    if (name.empty()) throw starcal::app::CommandError("fit: --methods: empty name in '" + list + "'");
    out.push_back(std::move(name));
    start = comma + 1;
  }
  return out;
}

}  // namespace

namespace {

/// The command's options, into `a`.
void add_fit_options(CLI::App* sub, FitArgs& args) {
  FitArgs* a = &args;
  sub->add_option("campaign", a->campaigns,
                  "campaign CSV(s) (azimuth_deg,elevation_deg,x_px,y_px; one row per frame; optional temperature_c, degC: "
                  "rows of two or more temperature plateaus fit the temperature model)")
      ->required();
  sub->add_option("--validation", a->validation, "validation CSV (same columns; with temperature_c for a temperature model); without it: cross-validation (leave one node out; 10 folds for radial and the neural net), pessimistic for zone division");
  sub->add_option("--table", a->table, "output packed coefficient table")->required();
  sub->add_option("--scurve-scan", a->scurve_scan,
                  "sub-pixel scan CSV (same columns): fit the pixel-phase (S-curve) bias, remove it from every centroid "
                  "before the polynomial and zone fits; the table is then zone + S-curve (with several temperature plateaus: "
                  "fitted on the reference plateau's campaign, removed from every plateau before the temperature model)");
  sub->add_option("--report", a->report,
                  "output report JSON (without it: no report, and plots only with --plots; `inspect --report` then "
                  "has nothing to check the table against)");
  starcal::app::add_scalar_option(sub, a->scalar, "table scalar: f64, f32 or fixed")->capture_default_str();
  sub->add_option("--core-deg", a->core_deg, "half-width of the core field for the pinhole fit, degrees")
      ->check(starcal::app::finite_in(0.0, 90.0, true))
      ->capture_default_str();
  sub->add_option("--stars", a->stars, "stars per attitude for the attitude estimate")
      ->check(starcal::app::integer_in(1, 100000))
      ->capture_default_str();
  sub->add_option("--plots", a->plots, "plot folder (default: <report without .json>-plots)");
  sub->add_option("--detector-width", a->width, "detector width, px")
      ->check(starcal::app::integer_in(8, 32768))
      ->capture_default_str();
  sub->add_option("--detector-height", a->height, "detector height, px")
      ->check(starcal::app::integer_in(8, 32768))
      ->capture_default_str();
  sub->add_option("--methods", a->methods,
                  "models to compare, comma-separated: zone and polynomial always run; radial and neural_net on request "
                  "(default: all)");
  sub->add_flag("--quiet", a->quiet, "no progress lines on stderr");
  sub->add_flag("--star-sigma", a->star_sigma,
                "also write the star weights: each cell's 1σ of a star direction (held-out residuals of the table on "
                "--validation plus the campaign's frame-to-frame scatter) as the table's star-weight block; needs "
                "--validation, not with a temperature model (report: star_sigma)");
  starcal::app::add_turntable_format_options(sub, a->columns, a->angle_unit);
  sub->add_option("--node-tolerance-deg", a->node_tolerance_deg,
                  "rows whose azimuths (elevations) agree within this are one lattice node (default: a quarter of the "
                  "lattice spacing found in the file, which holds measured encoder angles)")
      ->check(starcal::app::finite_in(0.0, 90.0, true));
  sub->add_option("--plateau-width-c", a->plateau_width_c,
                  "largest temperature spread of one plateau, degC (plateaus are at least 5 degC apart)")
      ->check(starcal::app::finite_in(0.0, starcal::ground::kPlateauGapC, true))
      ->capture_default_str();
  auto* export_opencv = sub->add_option("--export-opencv", a->export_opencv,
                  "also write an OpenCV camera model (FileStorage YAML), fitted to the same nodes; "
                  "its figures are methods.opencvN of the report (N = its coefficients), the choice opencv_camera");
  sub->add_option("--opencv-model", a->opencv_model,
                  "the OpenCV model written: 5, 8, 12 or 14 coefficients (k1 k2 p1 p2 k3 [k4 k5 k6] [s1 s2 s3 s4] "
                  "[tx ty]); default: all four are fitted and the fewest within 10 % of the best held-out figure is written")
      ->check(CLI::IsMember({5, 8, 12, 14}))
      ->needs(export_opencv);
}

/// The library call's options from the command line's.
starcal::ground::FitCommandOptions fit_options(const std::shared_ptr<FitArgs>& a) {
  starcal::ground::FitCommandOptions o;
  for (const auto& c : a->campaigns) o.campaigns.emplace_back(c);
  o.campaign = o.campaigns.front();
  o.validation = a->validation;
  o.table = a->table;
  o.report = a->report;
  o.plots = a->plots;
  o.scurve_scan = a->scurve_scan;
  o.scalar = a->scalar;
  o.command_line = starcal::app::invocation();
  o.export_opencv = a->export_opencv;
  o.opencv_model = a->opencv_model;
  o.star_sigma = a->star_sigma;
  o.format = starcal::app::turntable_format(a->columns, a->angle_unit);
  o.campaign_options.angle_tolerance_deg = a->node_tolerance_deg;
  o.plateau_width_c = a->plateau_width_c;
  o.fit.core_half_deg = a->core_deg;
  o.fit.stars = a->stars;
  o.fit.detector_width_px = a->width;
  o.fit.detector_height_px = a->height;
  if (!a->methods.empty()) o.fit.methods = split_methods(a->methods);
  auto progress = std::make_shared<starcal::app::ProgressLine>("starcal fit");
  if (!a->quiet) o.fit.progress = [progress](std::string_view s, std::size_t d, std::size_t t) { (*progress)(s, d, t); };
  if (!(a->core_deg > 0.0)) throw starcal::app::CommandError("fit: --core-deg must be positive");
  if (a->stars < 1) throw starcal::app::CommandError("fit: --stars must be at least 1");
  return o;
}

/// Fits, prints the summary, what was written and the store the table needs.
void run_fit(const std::shared_ptr<FitArgs>& a) {
  const starcal::ground::FitCommandOptions o = fit_options(a);
  const auto r = starcal::ground::run_fit_command(o);
  for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
  std::cout << r.summary;
  const std::size_t named = 1 + (a->report.empty() ? 0 : 1) + (a->export_opencv.empty() ? 0 : 1);
  std::cout << "wrote " << a->table << (a->report.empty() ? std::string() : ", " + a->report)
            << (a->export_opencv.empty() ? std::string() : ", " + a->export_opencv) << " and "
            << (r.written.size() - named) << " plot files" << (a->report.empty() ? " (no report)" : "") << "\n";
  // The store the flight software needs for this table (inspect prints the same).
  const auto bytes = starcal::ground::read_table_file(a->table);
  starcal::common::TableHeader h;
  if (starcal::common::parse_table_header(bytes.data(), bytes.size(), h) == starcal::common::TableStatus::kOk) {
    std::cout << "store capacity: " << starcal::ground::store_capacity_text(h.nx, h.ny) << "\n";
  }
}

}  // namespace

void starcal::app::add_fit_command(CLI::App& app) {
  auto a = std::make_shared<FitArgs>();
  auto* sub = app.add_subcommand("fit", "Fit a turntable campaign: alignment, pinhole, polynomial, zone mesh; write table, report, plots");
  add_fit_options(sub, *a);
  sub->callback([a] { run_fit(a); });
}
