// starcal demo [--out DIR]: the whole chain on the built-in paper-like sensor:
// simulate, fit (through the files, as a user would), and print the paper's
// Table 1 with our figures beside the paper's; then beyond the paper, the
// S-curve compensation, the temperature model and the recalibration from
// identified stars on orbit. The whole output set is written or nothing
// (DemoOutputs).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/fit/fit_command.hpp"
#include "starcal/ground/fit/scurve_fit.hpp"
#include "starcal/ground/recal/recalibrate.hpp"
#include "starcal/ground/sim/orbit_simulator.hpp"
#include "starcal/ground/sim/simulator.hpp"
#include "starcal/ground/sim/star_list.hpp"

namespace {

struct PaperRow {
  const char* key;
  const char* label;
  double x, y;
};
constexpr PaperRow kPaper[] = {{"radial", "Radial distortion formula", 13.6, 16.2},
                               {"polynomial", "Polynomial", 11.2, 10.8},
                               {"zone", "Proposed method (zone division)", 7.3, 8.6},
                               {"neural_net", "Neural net", 7.8, 9.0}};

/// The demo's whole output set: every file is staged beside its target as
/// the steps go (a later step reads what an earlier one staged: the fits
/// read the simulated campaigns, the recalibration the fitted table), and
/// the sets are committed together at the end, so that a failure in any
/// step leaves the output folder as it was (the folders the demo created
/// are removed with the temporaries).
class DemoOutputs {
 public:
  DemoOutputs() = default;
  DemoOutputs(const DemoOutputs&) = delete;
  DemoOutputs& operator=(const DemoOutputs&) = delete;
  ~DemoOutputs() {
    sets_.clear();  // the temporaries first
    if (committed_) return;
    std::error_code ec;
    for (auto it = created_.rbegin(); it != created_.rend(); ++it) std::filesystem::remove_all(*it, ec);
  }

  /// Checks an output folder and creates it (and its missing parents) when new.
  void folder(const std::filesystem::path& dir) {
    starcal::ground::check_output_folder({dir, "output folder"});
    std::filesystem::path top;
    for (std::filesystem::path p = dir; !p.empty() && !std::filesystem::exists(p); p = p.parent_path()) {
      top = p;
      if (p == p.parent_path()) break;
    }
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw starcal::app::CommandError(dir.string() + ": cannot create: " + ec.message());
    if (!top.empty()) created_.push_back(top);
  }

  /// A set of files (paths and contents), staged now, committed at the end.
  void stage(std::span<const starcal::ground::FileRole> outputs, std::span<const std::string> contents) {
    auto& set = *sets_.emplace_back(std::make_unique<starcal::ground::StagedOutputs>(
        std::span<const starcal::ground::FileRole>{}, outputs));
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      set.stage(outputs[k].path, std::string_view(contents[k]));
      staged_[outputs[k].path] = set.staged_file(outputs[k].path);
    }
  }

  /// A fit's outputs (prepare_fit_command), staged now.
  void stage(const starcal::ground::FitOutputFiles& files) {
    auto& set = *sets_.emplace_back(std::make_unique<starcal::ground::StagedOutputs>(files.inputs, files.outputs));
    starcal::ground::stage_fit_outputs(files, set, created_);
    for (const auto& f : files.staged) staged_[f.first] = set.staged_file(f.first);
  }

  /// Where a staged output's bytes are until the commit.
  const std::filesystem::path& staged(const std::filesystem::path& path) const { return staged_.at(path); }

  /// Fit options that read these staged files under their own names.
  void read_staged(starcal::ground::FitCommandOptions& o) const {
    for (const auto& [path, tmp] : staged_) o.read_from[path] = tmp;
  }

  void commit() {
    for (auto& set : sets_) set->commit();
    committed_ = true;
  }

 private:
  std::vector<std::unique_ptr<starcal::ground::StagedOutputs>> sets_;
  std::map<std::filesystem::path, std::filesystem::path> staged_;
  std::vector<std::filesystem::path> created_;
  bool committed_ = false;
};

/// A fit of staged inputs, its outputs staged.
starcal::ground::FitCommandResult staged_fit(DemoOutputs& out, starcal::ground::FitCommandOptions& o) {
  out.read_staged(o);
  starcal::ground::FitOutputFiles files;
  starcal::ground::FitCommandResult r = starcal::ground::prepare_fit_command(o, files);
  out.stage(files);
  return r;
}

/// "x / y (max x / y)": a 3 sigma pair with the largest |error| beside it.
std::string with_max(const starcal::ground::AxisFigures& f) {
  char b[96];
  std::snprintf(b, sizeof b, "%6.2f / %-6.2f (max %.2f / %.2f)", f.x_3sigma_arcsec, f.y_3sigma_arcsec, f.x_max_arcsec,
                f.y_max_arcsec);
  return b;
}

/// The same for the recalibration's held-out stars (their max from the points).
std::string with_max(const starcal::ground::HoldoutFigures& f) {
  double mx = 0.0, my = 0.0;
  for (const auto& p : f.points) {
    mx = std::max(mx, std::abs(p.ex_arcsec));
    my = std::max(my, std::abs(p.ey_arcsec));
  }
  char b[96];
  std::snprintf(b, sizeof b, "%8.2f / %-8.2f (max %.2f / %.2f)", f.x_3sigma_arcsec, f.y_3sigma_arcsec, mx, my);
  return b;
}

/// Beyond the paper: a sensor whose centroid is the windowed centre of
/// gravity of a pixel-sampled PSF (preset "physical"), fitted without and
/// with the pixel-phase (S-curve) correction from a sub-pixel scan.
void beyond_the_paper(DemoOutputs& out, const std::filesystem::path& dir) {
  using namespace starcal::ground;
  out.folder(dir);
  const SensorModel sensor = preset_sensor("physical");
  const SimulationConfig cfg = preset_config("physical");
  const SimulatedCampaign sim = simulate(sensor, cfg);
  const SimulatedScan scan = simulate_scan(sensor, cfg, ScanConfig{});
  nlohmann::json truth = truth_json(sim);
  truth["scan"] = scan_truth_json(sensor, scan);
  const FileRole files[] = {{dir / "campaign.csv", "campaign"},
                            {dir / "validation.csv", "validation set"},
                            {dir / "scan.csv", "sub-pixel scan"},
                            {dir / "truth.json", "truth"}};
  const std::string text[] = {rows_to_csv(sim.campaign, "starcal demo: physical preset, one row per frame"),
                              rows_to_csv(sim.validation, "starcal demo: physical preset, validation points"),
                              rows_to_csv(scan.rows, "starcal demo: physical preset, sub-pixel scan"),
                              truth.dump(2) + "\n"};
  out.stage(files, text);
  FitCommandOptions o;
  o.campaign = dir / "campaign.csv";
  o.validation = dir / "validation.csv";
  o.scurve_scan = dir / "scan.csv";
  o.table = dir / "table.bin";
  o.report = dir / "report.json";
  o.plots = dir / "plots";
  const FitCommandResult r = staged_fit(out, o);
  if (!r.scurve) throw std::logic_error("demo: the physical preset's own scan was left out: " + r.scurve_rejected.dump());
  const AxisFigures zone = true_frame_figures(r.fit, sim.validation, sim.validation_true_direction);
  const AxisFigures comp =
      true_frame_figures(r.scurve->corrected, sim.validation, sim.validation_true_direction, &r.scurve->scurve.model);
  const ScurveFit& s = r.scurve->scurve;
  std::printf("\nBeyond the paper: pixel-phase (S-curve) compensation, physical preset (3x3-window centre of gravity\n"
              "of a pixel-sampled Gaussian PSF, sigma %.2f px on axis to %.2f px in the corners), %zu scan sites\n",
              sensor.psf.sigma_axis_px, sensor.psf.sigma_corner_px, s.sites.size());
  double lo = 1e300, hi = 0.0;
  for (const auto& f : s.sites) {
    lo = std::min({lo, f.amplitude_x_px, f.amplitude_y_px});
    hi = std::max({hi, f.amplitude_x_px, f.amplitude_y_px});
  }
  std::printf("S-curve: %d bins (held-out scan rms %.4f px), amplitude %.3f to %.3f px over the sites and axes\n",
              s.model.bins, s.held_out_rms_px, lo, hi);
  std::printf("%-34s %16s\n", "validation 3 sigma, true frame", "x / y arcsec (max |error|)");
  std::printf("%-34s %s\n", "zone division (the paper's method)", with_max(zone).c_str());
  std::printf("%-34s %s\n", "zone division + S-curve", with_max(comp).c_str());
  std::printf("Outputs in %s: campaign.csv, validation.csv, scan.csv, truth.json, table.bin, report.json, plots/\n",
              dir.string().c_str());
}

/// Beyond the paper: the thermal preset's plateau campaigns (-20, 20, 60
/// degC) fitted as one table at the middle plateau and as the temperature
/// model, both at the validation temperatures (0, 20, 40 degC).
void thermal_line(DemoOutputs& out, const std::filesystem::path& dir) {
  using namespace starcal::ground;
  out.folder(dir);
  const SensorModel sensor = preset_sensor("thermal");
  const ThermalSimulation sim = simulate_thermal(sensor, preset_config("thermal"));
  FitCommandOptions o;
  std::vector<FileRole> files;
  std::vector<std::string> text;
  for (std::size_t k = 0; k < sim.plateau_c.size(); ++k) {
    o.campaigns.push_back(dir / thermal_campaign_file_name(sim.plateau_c[k]));
    files.push_back({o.campaigns.back(), "campaign"});
    text.push_back(rows_to_csv(sim.plateaus[k], "starcal demo: thermal preset, one plateau"));
  }
  o.campaign = o.campaigns.front();
  o.validation = dir / "validation.csv";
  files.push_back({o.validation, "validation set"});
  text.push_back(rows_to_csv(sim.validation, "starcal demo: thermal preset, validation points"));
  files.push_back({dir / "truth.json", "truth"});
  text.push_back(thermal_truth_json(sim).dump(2) + "\n");
  out.stage(files, text);
  o.table = dir / "table.bin";
  o.report = dir / "report.json";
  o.plots = dir / "plots";
  o.fit.methods = {"polynomial", "zone"};
  const FitCommandResult r = staged_fit(out, o);
  const ThermalFit& t = *r.thermal;
  std::printf("\nBeyond the paper: temperature model, thermal preset (plateaus");
  for (const auto& p : t.plateaus) std::printf(" %.1f", p.temperature_c);
  std::printf(" degC; order %d, reference %.1f degC)\n", static_cast<int>(t.model.thermal->order), t.model.thermal->reference_c);
  std::printf("%-22s %-37s %s\n", "validation 3 sigma", "one table at T_ref (max)", "temperature model (max)");
  for (const auto& b : t.by_temperature) {
    std::printf("%8.1f degC (%3zu pts) %-37s %s\n", b.temperature_c, b.zone.points, with_max(b.zone).c_str(),
                with_max(b.zone_thermal).c_str());
  }
  std::printf("Outputs in %s: campaign_*.csv, validation.csv, truth.json, table.bin, report.json, plots/\n",
              dir.string().c_str());
}

/// Beyond the paper: the paper sensor on orbit after a change of optics (the
/// orbit preset), its ground table (fitted above on the same sensor's
/// campaign) against the table recalibrated from the identified stars, on
/// frames never fitted; and the same fit without the observer velocity.
void orbit_line(DemoOutputs& out, const std::filesystem::path& dir, const std::filesystem::path& ground_table) {
  using namespace starcal::ground;
  out.folder(dir);
  const OrbitConfig oc;
  const OrbitSimulation sky = simulate_orbit(preset_sensor("paper"), oc, bright_star_list());
  const std::string comment = "starcal demo: orbit preset";
  const FileRole outputs[] = {{dir / "observations.csv", "sky observations"},
                              {dir / "observations_no_velocity.csv", "sky observations without velocity"},
                              {dir / "holdout.csv", "sky holdout observations"},
                              {dir / "truth.json", "truth"}};
  const std::string text[] = {observations_to_csv(sky, sky.fit, true, comment + ", fit frames"),
                              observations_to_csv(sky, sky.fit, false, comment + ", fit frames without velocity"),
                              observations_to_csv(sky, sky.holdout, true, comment + ", holdout frames"),
                              nlohmann::json{{"orbit", orbit_truth_json(sky)}}.dump(2) + "\n"};
  out.stage(outputs, text);
  RecalibrateOptions o;
  o.table = out.staged(ground_table);
  o.observations = {out.staged(outputs[0].path)};
  o.score = {out.staged(outputs[2].path)};
  const RecalibrationResult with = recalibrate(o);
  o.observations = {out.staged(outputs[1].path)};
  o.score.clear();  // the held-out file carries the velocity columns
  const RecalibrationResult without = recalibrate(o);
  const FileRole table[] = {{dir / "table.bin", "recalibrated table"}};
  const std::string table_bytes[] = {std::string(with.new_table.begin(), with.new_table.end())};
  out.stage(table, table_bytes);
  const auto ppm = [](const RecalibrationResult& r) { return 1e6 * r.fit.change.df_px / r.base_f; };
  const auto se_ppm = [](const RecalibrationResult& r) { return 1e6 * std::sqrt(r.fit.covariance(0, 0)) / r.base_f; };
  std::printf("\nBeyond the paper: recalibration from identified stars, orbit preset (the paper sensor after a change of\n"
              "optics chosen by the simulator: f %+.0f ppm, principal point %+.1f / %+.1f px, k1 %+.3f; %zu fit frames, "
              "%zu held-out frames)\n",
              oc.change.focal_ppm, oc.change.x0_px, oc.change.y0_px, oc.change.k1, with.frames_read.size(),
              with.separate->frames_used);
  std::printf("%-44s %s\n", "held-out frames, 3 sigma", "x / y arcsec (max |error|)");
  std::printf("%-44s %s\n", "ground table on orbit", with_max(with.separate->before).c_str());
  std::printf("%-44s %s\n", "recalibrated", with_max(with.separate->after).c_str());
  std::printf("focal change: truth %+.1f ppm, recovered %+.1f +- %.1f ppm; without the velocity columns (aberration "
              "left in) %+.1f ppm\n",
              oc.change.focal_ppm, ppm(with), se_ppm(with), ppm(without));
  std::printf("Outputs in %s: observations*.csv, holdout.csv, truth.json, table.bin\n", dir.string().c_str());
}

void run(const std::string& out_dir) {
  using namespace starcal::ground;
  const std::filesystem::path dir(out_dir);
  DemoOutputs out;
  out.folder(dir);
  const SensorModel sensor = preset_sensor("paper");
  const SimulationConfig cfg = preset_config("paper");
  const SimulatedCampaign sim = simulate(sensor, cfg);
  const FileRole files[] = {{dir / "campaign.csv", "campaign"}, {dir / "validation.csv", "validation set"},
                            {dir / "truth.json", "truth"}};
  const std::string text[] = {rows_to_csv(sim.campaign, "starcal demo: paper preset, one row per frame"),
                              rows_to_csv(sim.validation, "starcal demo: validation points"),
                              truth_json(sim).dump(2) + "\n"};
  out.stage(files, text);
  FitCommandOptions o;
  o.campaign = dir / "campaign.csv";
  o.validation = dir / "validation.csv";
  o.table = dir / "table.bin";
  o.report = dir / "report.json";
  o.plots = dir / "plots";
  o.command_line = starcal::app::invocation();
  const FitCommandResult r = staged_fit(out, o);
  std::cout << r.summary << "\n";
  std::printf("Table 1 (the paper): calibration residual, 3 sigma, arcsec, on the %s (%zu points)\n",
              r.fit.validation_kind == "validation_set" ? "validation set" : "nodes by cross-validation",
              r.fit.validation_points.size());
  std::printf("%-34s %16s   %s\n", "Calibration method", "paper x / y", "starcal x / y (max |error|)");
  for (const auto& row : kPaper) {
    const MethodResult* m = r.fit.method(row.key);
    char ours[96];
    if (m != nullptr) {
      std::snprintf(ours, sizeof ours, "%s", with_max(m->validation).c_str());
    } else {
      std::snprintf(ours, sizeof ours, "n/a");
    }
    std::printf("%-34s %6.1f / %-6.1f   %s\n", row.label, row.x, row.y, ours);
  }
  std::printf("Boundary jump (3 sigma): paper 0.144\", starcal %.3f\"\n", r.fit.jump.three_sigma_arcsec);
  std::printf("Attitude estimate, N = %d stars (zone): paper 1.7 / 2.0\", starcal %.2f / %.2f\"\n", r.fit.stars,
              r.fit.attitude_x_3sigma_arcsec, r.fit.attitude_y_3sigma_arcsec);
  std::printf("Outputs in %s: campaign.csv, validation.csv, truth.json, table.bin, report.json, plots/\n", dir.string().c_str());
  beyond_the_paper(out, dir / "physical");
  thermal_line(out, dir / "thermal");
  orbit_line(out, dir / "orbit", o.table);
  out.commit();
}

}  // namespace

void starcal::app::add_demo_command(CLI::App& app) {
  auto out = std::make_shared<std::string>("demo-out");
  auto* sub = app.add_subcommand("demo", "Simulate the paper's sensor, fit it, write table/report/plots, print Table 1");
  sub->add_option("--out", *out, "output folder")->capture_default_str();
  sub->callback([out] { run(*out); });
}
