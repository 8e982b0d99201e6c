// starcal sky: the sky test of seed §2.2 on the simulated sensor — simulate a
// turntable campaign of the sensor, fit it, then fly a staring tracker under
// a drifting synthetic sky and compare each model's low-frequency attitude
// error with the estimate from calibration (ground/sky/include/starcal/ground/sky/sky_pipeline.hpp).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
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
  if (a.scalar == "f64") o.scalar = starcal::common::ScalarKind::kF64;
  else if (a.scalar == "f32") o.scalar = starcal::common::ScalarKind::kF32;
  else if (a.scalar == "fixed") o.scalar = starcal::common::ScalarKind::kFixed;
  else throw starcal::app::CommandError("sky: --scalar must be f64, f32 or fixed, not '" + a.scalar + "'");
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
  if (!a.table_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.table_dir, ec);
    if (ec) throw starcal::app::CommandError("sky: cannot create " + a.table_dir + ": " + ec.message());
    o.table_dir = a.table_dir;
  }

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

  if (!a.plots.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.plots, ec);
    if (ec) throw starcal::app::CommandError("sky: cannot create " + a.plots + ": " + ec.message());
    for (const auto& [name, svg] : plots) write_file_atomically(std::filesystem::path(a.plots) / name, svg);
    std::printf("plots: %s (%zu files)\n", a.plots.c_str(), plots.size());
  }
  if (!a.report.empty()) {
    write_file_atomically(a.report, report);
    std::printf("report: %s\n", a.report.c_str());
  }
}

starcal::app::Registration reg{[](CLI::App& app) {
  auto args = std::make_shared<SkyArgs>();
  auto* sub = app.add_subcommand(
      "sky", "Sky test (seed 2.2): calibrate the simulated sensor, then measure each model's low-frequency attitude "
             "error under a drifting sky and compare it with the calibration estimate");
  sub->add_option("--report", args->report, "write the sky report JSON here");
  sub->add_option("--plots", args->plots, "write the SVG pictures (star trails, attitude error) into this folder");
  sub->add_option("--table-dir", args->table_dir, "write the packed tables the sky test loaded into this folder");
  sub->add_option("--preset", args->preset, "simulator preset of the sensor (default paper)");
  sub->add_option("--campaign-seed", args->campaign_seed, "seed of the simulated calibration campaign (default 1)");
  sub->add_option("--seed", args->seed, "seed of the sky: catalogue, pointing, noise (default 7)");
  sub->add_option("--frames", args->frames, "frames (default 12000)");
  sub->add_option("--period-s", args->period_s, "frame period in seconds (default 0.33)");
  sub->add_option("--stars", args->stars, "mean stars per frame; sets the limiting magnitude (default 18)");
  sub->add_option("--drift-deg-per-s", args->drift_rate,
                  "sky rotation rate, deg/s (default 0.0606: a 99-minute LEO orbit; 0.00418 = Earth rotation)");
  sub->add_option("--drift-axis-deg", args->drift_axis_deg,
                  "direction of the rotation axis in the sensor x-y plane, degrees from x (default 30)");
  sub->add_option("--trend-window-s", args->trend_window_s, "moving-average window of the trend, seconds (default 15)");
  sub->add_option("--scalar", args->scalar, "flight runtime scalar for the table models: f64|f32|fixed (default f64)");
  sub->add_flag("--flat-noise", args->flat_noise, "same centroid noise for every star (default: grows with magnitude)");
  sub->callback([args] { run(*args); });
}};

}  // namespace
