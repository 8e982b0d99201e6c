// starcal sky: the sky test of the paper's §2.2 on the simulated sensor — simulate a
// turntable campaign of the sensor, fit it, then fly a staring tracker under
// a drifting synthetic sky and compare each model's low-frequency attitude
// error with the estimate from calibration (ground/sky/include/starcal/ground/sky/sky_pipeline.hpp);
// then fly the same sky again with the zone table's star weights, equal
// weights against 1/σ² (ground/sky/include/starcal/ground/sky/sky_weights.hpp).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "scalar_option.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/sky/sky_pipeline.hpp"
#include "starcal/ground/sky/sky_weights.hpp"

namespace {

struct SkyArgs {
  std::string report;
  std::string plots;
  std::string table_dir;
  std::string preset = "paper";
  std::string scalar = "f64";
  std::uint64_t campaign_seed = 1;
  std::uint64_t seed = 7;
  int frames = 12000;
  double period_s = 0.33;
  double stars = 18.0;
  double drift_rate = 360.0 / 5940.0;
  double drift_axis_deg = 30.0;
  double trend_window_s = 15.0;
  bool flat_noise = false;
};

/// The pipeline's options from the command line (each value checked).
starcal::ground::SkyPipelineOptions pipeline_options(const SkyArgs& a) {
  starcal::ground::SkyPipelineOptions o;
  o.preset = a.preset;
  o.campaign_seed = a.campaign_seed;
  o.scalar = starcal::app::scalar_kind(a.scalar);
  if (a.frames < 2) throw starcal::app::CommandError("sky: --frames must be at least 2");
  if (!(a.period_s > 0.0)) throw starcal::app::CommandError("sky: --period-s must be positive");
  if (!(a.stars >= 3.0 && a.stars <= 1000.0)) throw starcal::app::CommandError("sky: --stars must be in [3, 1000]");
  if (!(a.drift_rate >= 0.0 && a.drift_rate <= 10.0))
    throw starcal::app::CommandError("sky: --drift-deg-per-s must be in [0, 10]");
  if (!(a.trend_window_s >= 0.0)) throw starcal::app::CommandError("sky: --trend-window-s must be non-negative");
  o.sky.frames = a.frames;
  o.sky.period_s = a.period_s;
  o.sky.mean_stars = a.stars;
  o.sky.seed = a.seed;
  o.sky.drift_rate_deg_per_s = a.drift_rate;
  o.sky.drift_axis_deg = a.drift_axis_deg;
  o.sky.trend_window_s = a.trend_window_s;
  o.sky.magnitude_noise = !a.flat_noise;
  return o;
}

/// Tables, plots and report as one set (no two the same file, none a
/// folder, FIFO, device, link to a descriptor or system file).
std::vector<starcal::ground::FileRole> output_set(const SkyArgs& a, const std::vector<std::string>& tables,
                                                  const std::vector<std::string>& plots) {
  std::vector<starcal::ground::FileRole> outputs;
  for (const auto& name : tables) outputs.push_back({std::filesystem::path(a.table_dir) / name, "table"});
  for (const auto& name : plots) outputs.push_back({std::filesystem::path(a.plots) / name, "plot"});
  if (!a.report.empty()) outputs.push_back({a.report, "report"});
  return outputs;
}

/// The folders, the report and the tables (their names are fixed:
/// sky_<model>.bin), checked before the long run; the whole set is checked
/// again under the folder locks before the first byte is written.
void check_outputs_before_run(const SkyArgs& a) {
  using namespace starcal::ground;
  if (!a.table_dir.empty()) check_output_folder({a.table_dir, "table folder"});
  if (!a.plots.empty()) check_output_folder({a.plots, "plot folder"});
  check_output_paths({}, output_set(a, a.table_dir.empty() ? std::vector<std::string>{}
                                                           : std::vector<std::string>{"sky_zone.bin", "sky_polynomial.bin"},
                                    {}));
}

void print_summary(const starcal::ground::SkyPipelineOptions& o, const starcal::ground::SkyPipelineResult& r) {
  std::printf("sky test: %s sensor, %d frames at %.2f s (%.0f s), %.1f stars per frame (%d..%d), m_lim %.2f, "
              "%d distinct stars, trend %.0f s moving average\n",
              o.preset.c_str(), r.sky.frames_solved, o.sky.period_s, o.sky.frames * o.sky.period_s,
              r.sky.mean_stars_per_frame, r.sky.min_stars_per_frame, r.sky.max_stars_per_frame,
              r.sky.limiting_magnitude, r.sky.distinct_stars, o.sky.trend_window_s);
  std::printf("%-11s %-36s %13s %13s %13s %11s %11s\n", "model", "applied by", "calib. val", "estimated",
              "simulated", "ratio", "frozen/val");
  for (const auto& s : r.methods)
    std::printf("%-11s %-36s %6.2f/%-6.2f %6.2f/%-6.2f %6.2f/%-6.2f %5.2f/%-5.2f %5.2f/%-5.2f\n", s.name.c_str(),
                s.applied_by.c_str(), s.validation_x_3sigma_arcsec, s.validation_y_3sigma_arcsec,
                s.estimated_lsfe_x_arcsec, s.estimated_lsfe_y_arcsec, s.simulated_lsfe_x_arcsec,
                s.simulated_lsfe_y_arcsec, s.ratio_x, s.ratio_y,
                s.validation_x_3sigma_arcsec > 0 ? s.frozen_x_3sigma_arcsec / s.validation_x_3sigma_arcsec : 0.0,
                s.validation_y_3sigma_arcsec > 0 ? s.frozen_y_3sigma_arcsec / s.validation_y_3sigma_arcsec : 0.0);
  std::printf("(x/y, arcsec, 3 sigma; estimated = calibration validation / sqrt(%.1f); simulated = trend of the sky "
              "test; frozen/val = share of the validation figure left without the validation points' own noise and "
              "S-curve)\n",
              r.sky.mean_stars_per_frame);
  for (const auto& s : r.methods)
    std::printf("%-11s max |error|: calib. val %.2f/%.2f, sky attitude %.2f/%.2f (3 sigma %.2f/%.2f) arcsec\n",
                s.name.c_str(), s.validation_x_max_arcsec, s.validation_y_max_arcsec, s.total_x_max_arcsec,
                s.total_y_max_arcsec, s.total_x_3sigma_arcsec, s.total_y_3sigma_arcsec);
  std::printf("time: simulate + fit %.2f s, sky %.2f s\n", r.seconds_simulate_fit, r.seconds_sky);
}

void print_weights(const starcal::ground::SkyWeightsResult& w) {
  const auto& u = w.unweighted();
  const auto& v = w.weighted();
  std::printf("star weights (zone table, %d frames): attitude error 3 sigma x/y %.3f/%.3f arcsec (max %.3f/%.3f) "
              "unweighted, %.3f/%.3f (max %.3f/%.3f) weighted by 1/sigma^2 (star sigma %.3f/%.3f arcsec over the "
              "field)\n",
              w.sky.frames_solved, u.total_x_3sigma_arcsec, u.total_y_3sigma_arcsec, u.total_x_max_arcsec,
              u.total_y_max_arcsec, v.total_x_3sigma_arcsec, v.total_y_3sigma_arcsec, v.total_x_max_arcsec,
              v.total_y_max_arcsec, w.sigma.sigma_x_arcsec, w.sigma.sigma_y_arcsec);
}

/// Stages every output beside its target, then renames them all.
void write_outputs(const SkyArgs& a, const starcal::ground::SkyPipelineResult& r,
                   const std::map<std::string, std::string>& plots, const std::string& report) {
  using namespace starcal::ground;
  std::vector<std::string> tables_written, plots_written;
  if (!a.table_dir.empty())
    for (const auto& [name, bytes] : r.tables) tables_written.push_back(name);
  for (const auto& [name, svg] : plots) plots_written.push_back(name);
  const std::vector<FileRole> outputs = output_set(a, tables_written, plots_written);
  if (outputs.empty()) return;
  StagedOutputs set({}, outputs);
  for (const std::string& folder : {a.table_dir, a.plots}) {
    if (folder.empty()) continue;
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) throw starcal::app::CommandError("sky: cannot create " + folder + ": " + ec.message());
  }
  if (!a.table_dir.empty())
    for (const auto& [name, bytes] : r.tables) set.stage(std::filesystem::path(a.table_dir) / name, std::span(bytes));
  for (const auto& [name, svg] : plots) set.stage(std::filesystem::path(a.plots) / name, svg);
  if (!a.report.empty()) set.stage(a.report, report);
  set.commit();
}

void run(const SkyArgs& a) {
  using namespace starcal::ground;
  const SkyPipelineOptions o = pipeline_options(a);
  check_outputs_before_run(a);
  // Everything is computed before anything is written.
  const SkyPipelineResult r = run_sky_pipeline(o);
  const SkyWeightsResult w = run_sky_weights(r);
  const auto plots = a.plots.empty() ? std::map<std::string, std::string>{} : sky_plots(r);
  nlohmann::json j = sky_report_json(r);
  j["star_weights"] = sky_weights_json(w);
  const std::string report = j.dump(2) + "\n";
  print_summary(o, r);
  print_weights(w);
  write_outputs(a, r, plots, report);
  if (!a.table_dir.empty()) std::printf("tables: %s (%zu files)\n", a.table_dir.c_str(), r.tables.size());
  if (!a.plots.empty()) std::printf("plots: %s (%zu files)\n", a.plots.c_str(), plots.size());
  if (!a.report.empty()) std::printf("report: %s\n", a.report.c_str());
}

}  // namespace

void starcal::app::add_sky_command(CLI::App& app) {
  auto args = std::make_shared<SkyArgs>();
  auto* sub = app.add_subcommand(
      "sky", "Sky test (the paper's §2.2): calibrate the simulated sensor, then measure each model's low-frequency attitude "
             "error under a drifting sky and compare it with the calibration estimate; then the zone table's attitude "
             "error with and without per-star weights (1/sigma^2 of the table's star-weight block, report "
             "star_weights)");
  sub->add_option("--report", args->report, "write the sky report JSON here");
  sub->add_option("--plots", args->plots, "write the SVG pictures (star trails, attitude error) into this folder");
  sub->add_option("--table-dir", args->table_dir, "write the packed tables the sky test loaded into this folder");
  sub->add_option("--preset", args->preset, "simulator preset of the sensor (default paper)");
  sub->add_option("--campaign-seed", args->campaign_seed, "seed of the simulated calibration campaign (default 1)")
      ->check(starcal::app::unsigned_integer());
  sub->add_option("--seed", args->seed, "seed of the sky: catalogue, pointing, noise (default 7)")
      ->check(starcal::app::unsigned_integer());
  sub->add_option("--frames", args->frames, "frames (default 12000)")->check(starcal::app::integer_in(2, 10000000));
  sub->add_option("--period-s", args->period_s, "frame period in seconds (default 0.33)")
      ->check(starcal::app::finite_in(0.0, 3600.0, true));
  sub->add_option("--stars", args->stars, "mean stars per frame; sets the limiting magnitude (default 18)")
      ->check(starcal::app::finite_in(3.0, 1000.0));
  sub->add_option("--drift-deg-per-s", args->drift_rate,
                  "sky rotation rate, deg/s (default 0.0606: a 99-minute LEO orbit; 0.00418 = Earth rotation)")
      ->check(starcal::app::finite_in(0.0, 10.0));
  sub->add_option("--drift-axis-deg", args->drift_axis_deg,
                  "direction of the rotation axis in the sensor x-y plane, degrees from x (default 30)")
      ->check(starcal::app::finite_in(-360.0, 360.0));
  sub->add_option("--trend-window-s", args->trend_window_s, "moving-average window of the trend, seconds (default 15)")
      ->check(starcal::app::finite_in(0.0, 1e6));
  starcal::app::add_scalar_option(sub, args->scalar, "flight runtime scalar for the table models: f64|f32|fixed (default f64)");
  sub->add_flag("--flat-noise", args->flat_noise, "centroid noise independent of magnitude (default: grows with magnitude; a preset's field-dependent noise "
                "stays, e.g. field_noise)");
  sub->callback([args] { run(*args); });
}
