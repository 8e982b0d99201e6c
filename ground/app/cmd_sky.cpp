// starcal sky: the sky test of the paper's §2.2 on the simulated sensor — simulate a
// turntable campaign of the sensor, fit it, then fly a staring tracker under
// a drifting synthetic sky and compare each model's low-frequency attitude
// error with the estimate from calibration (ground/sky/include/starcal/ground/sky/sky_pipeline.hpp).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "scalar_option.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/sky/sky_pipeline.hpp"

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

void run(const SkyArgs& a) {
  using namespace starcal::ground;
  SkyPipelineOptions o;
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
  // Tables, plots and report as one set (no two the same file, none a
  // folder, FIFO, device, link to a descriptor or system file): the folders,
  // the report and the tables (their names are fixed: sky_<model>.bin) are
  // checked before the long run, the whole set again under the folder locks
  // before the first byte is written.
  const auto output_set = [&](const std::vector<std::string>& tables, const std::vector<std::string>& plots) {
    std::vector<FileRole> outputs;
    for (const auto& name : tables) outputs.push_back({std::filesystem::path(a.table_dir) / name, "table"});
    for (const auto& name : plots) outputs.push_back({std::filesystem::path(a.plots) / name, "plot"});
    if (!a.report.empty()) outputs.push_back({a.report, "report"});
    return outputs;
  };
  if (!a.table_dir.empty()) check_output_folder({a.table_dir, "table folder"});
  if (!a.plots.empty()) check_output_folder({a.plots, "plot folder"});
  check_output_paths({}, output_set(a.table_dir.empty() ? std::vector<std::string>{}
                                                        : std::vector<std::string>{"sky_zone.bin", "sky_polynomial.bin"},
                                    {}));
  // Everything is computed before anything is written.
  const SkyPipelineResult r = run_sky_pipeline(o);
  const auto plots = a.plots.empty() ? std::map<std::string, std::string>{} : sky_plots(r);
  const std::string report = sky_report_json(r).dump(2) + "\n";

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
  std::printf("time: simulate + fit %.2f s, sky %.2f s\n", r.seconds_simulate_fit, r.seconds_sky);

  std::vector<std::string> tables_written, plots_written;
  if (!a.table_dir.empty())
    for (const auto& [name, bytes] : r.tables) tables_written.push_back(name);
  for (const auto& [name, svg] : plots) plots_written.push_back(name);
  const std::vector<FileRole> outputs = output_set(tables_written, plots_written);
  if (!outputs.empty()) {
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
  if (!a.table_dir.empty()) std::printf("tables: %s (%zu files)\n", a.table_dir.c_str(), r.tables.size());
  if (!a.plots.empty()) std::printf("plots: %s (%zu files)\n", a.plots.c_str(), plots.size());
  if (!a.report.empty()) std::printf("report: %s\n", a.report.c_str());
}

}  // namespace

void starcal::app::add_sky_command(CLI::App& app) {
  auto args = std::make_shared<SkyArgs>();
  auto* sub = app.add_subcommand(
      "sky", "Sky test (the paper's §2.2): calibrate the simulated sensor, then measure each model's low-frequency attitude "
             "error under a drifting sky and compare it with the calibration estimate");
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
  sub->add_flag("--flat-noise", args->flat_noise, "same centroid noise for every star (default: grows with magnitude)");
  sub->callback([args] { run(*args); });
}
