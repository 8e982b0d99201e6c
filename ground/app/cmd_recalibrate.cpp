// starcal recalibrate OBS.csv [OBS2.csv ...] (--table BASE.bin | --focal-px F --detector WxH
//   [--principal-point X,Y]) --table-out NEW.bin --report REPORT.json [--plots DIR]
//   [--free focal,principal_point,radial] [--catalog-epoch J] [--site LAT,LON,HEIGHT_M
//   [--pressure-hpa P] [--air-temperature-c T] [--relative-humidity H]]
// Recalibration of a table's optics from identified stars
// (starcal/ground/recal/recalibrate.hpp); the new table is the base table
// with the change folded in (recal_table.hpp).
#include <charconv>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/recal/recal_report.hpp"
#include "starcal/ground/recal/recalibrate.hpp"

namespace {

namespace g = starcal::ground;
using starcal::app::CommandError;

struct RecalArgs {
  std::vector<std::string> observations, score;
  std::string table, table_out, report, plots, detector, principal_point, free = "focal,principal_point,radial", site;
  double focal_px = 0.0, catalog_epoch = 2000.0, pressure_hpa = 1013.25, air_temperature_c = 10.0, humidity = 0.5;
};

/// "a<sep>b[<sep>c]" as numbers (all of them), or a CommandError.
std::vector<double> numbers(const std::string& text, char sep, std::size_t count, const char* option) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size() && out.size() < count) {
    std::size_t end = text.find(sep, start);
    if (end == std::string::npos) end = text.size();
    double v = 0.0;
    const auto r = std::from_chars(text.data() + start, text.data() + end, v);
    if (r.ec != std::errc{} || r.ptr != text.data() + end || !std::isfinite(v)) break;
    out.push_back(v);
    start = end + 1;
  }
  if (out.size() != count || start <= text.size()) {
    throw CommandError(std::string("recalibrate: ") + option + ": '" + text.substr(0, 60) + "' is not " +
                       std::to_string(count) + " numbers separated by '" + sep + "'");
  }
  return out;
}

g::FreeParameters parse_free(const std::string& list) {
  g::FreeParameters f{false, false, false};
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t comma = list.find(',', start);
    if (comma == std::string::npos) comma = list.size();
    const std::string name = list.substr(start, comma - start);
    if (name == "focal") f.focal = true;
    else if (name == "principal_point") f.principal_point = true;
    else if (name == "radial") f.radial = true;
    else throw CommandError("recalibrate: --free: '" + name + "' is not focal, principal_point or radial");
    start = comma + 1;
  }
  return f;
}

g::RecalibrateOptions options_from(const RecalArgs& a) {
  g::RecalibrateOptions o;
  for (const auto& p : a.observations) o.observations.emplace_back(p);
  if (!a.table.empty()) o.table = a.table;
  o.focal_px = a.focal_px;
  if (!a.detector.empty()) {
    const auto wh = numbers(a.detector, 'x', 2, "--detector");
    if (wh[0] != std::floor(wh[0]) || wh[1] != std::floor(wh[1]) || wh[0] < 8 || wh[1] < 8 || wh[0] > 32768 || wh[1] > 32768) {
      throw CommandError("recalibrate: --detector: '" + a.detector + "' is not WxH with whole numbers in [8, 32768]");
    }
    o.detector_width = static_cast<int>(wh[0]);
    o.detector_height = static_cast<int>(wh[1]);
  }
  if (a.table.empty() && (a.focal_px <= 0.0 || a.detector.empty())) {
    throw CommandError("recalibrate: give --table BASE.bin, or the nominal optics --focal-px F --detector WxH");
  }
  if (!a.principal_point.empty()) {
    const auto pp = numbers(a.principal_point, ',', 2, "--principal-point");
    o.principal_point = std::make_pair(pp[0], pp[1]);
  }
  o.free = parse_free(a.free);
  for (const auto& p : a.score) o.score.emplace_back(p);
  o.place.catalog_epoch_jyear = a.catalog_epoch;
  if (!a.site.empty()) {
    const auto s = numbers(a.site, ',', 3, "--site");
    if (std::fabs(s[0]) > 90.0 || std::fabs(s[1]) > 360.0 || s[2] < -500.0 || s[2] > 10000.0) {
      throw CommandError("recalibrate: --site: latitude within ±90°, longitude within ±360°, height -500..10000 m");
    }
    o.place.site = g::GroundSite{s[0], s[1], s[2], a.pressure_hpa, a.air_temperature_c, a.humidity, 0.55};
  }
  return o;
}

void write_outputs(const RecalArgs& a, const g::RecalibrationResult& r) {
  std::vector<g::FileRole> inputs;
  for (const auto& p : a.observations) inputs.push_back({p, "observations"});
  for (const auto& p : a.score) inputs.push_back({p, "scored observations"});
  if (!a.table.empty()) inputs.push_back({a.table, "base table"});
  std::vector<g::FileRole> outputs{{a.table_out, "table"}, {a.report, "report"}};
  g::RecalReportContext ctx;
  ctx.command_line = starcal::app::invocation();
  for (const auto& p : a.observations) ctx.inputs.push_back(g::input_file_facts(p));
  for (const auto& p : a.score) ctx.inputs.push_back(g::input_file_facts(p));
  if (!a.table.empty()) ctx.inputs.push_back(g::input_file_facts(a.table));
  ctx.base_table_path = a.table;
  ctx.table_path = a.table_out;
  ctx.plots_dir = a.plots;
  const std::string report = g::recalibration_report(r, ctx).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  const auto plots = a.plots.empty() ? decltype(g::recalibration_plots(r)){} : g::recalibration_plots(r);
  for (const auto& [name, text] : plots) outputs.push_back({std::filesystem::path(a.plots) / name, "plot"});
  g::check_output_paths(inputs, outputs);
  bool created = false;
  try {
    g::StagedOutputs out(inputs, outputs);
    out.stage(a.table_out, std::span<const std::uint8_t>(r.new_table));
    if (!a.plots.empty() && !std::filesystem::exists(a.plots)) {
      std::error_code ec;
      created = std::filesystem::create_directories(a.plots, ec);
      if (ec) throw std::runtime_error(a.plots + ": cannot create the plot folder: " + ec.message());
    }
    for (const auto& [name, text] : plots) out.stage(std::filesystem::path(a.plots) / name, text);
    out.stage(a.report, report);
    out.commit();
  } catch (...) {
    std::error_code ec;
    if (created) std::filesystem::remove_all(a.plots, ec);
    throw;
  }
}

}  // namespace

void starcal::app::add_recalibrate_command(CLI::App& app) {
  auto a = std::make_shared<RecalArgs>();
  auto* sub = app.add_subcommand("recalibrate", "Recalibrate a table's focal length, principal point and radial term from identified stars");
  sub->add_option("observations", a->observations,
                  "CSV(s) of identified stars: frame,x_px,y_px,ra_deg,dec_deg (optional pmra_mas_yr,pmdec_mas_yr, "
                  "time_utc or epoch_jyear, vx_km_s,vy_km_s,vz_km_s, temperature_c, mag)")
      ->required();
  auto* table = sub->add_option("--table", a->table, "base table (from fit, or an earlier recalibration)");
  auto* focal = sub->add_option("--focal-px", a->focal_px, "nominal focal length, px (no base table)")
                    ->check(starcal::app::finite_in(0.0, 32767.0, true));
  auto* det = sub->add_option("--detector", a->detector, "detector WxH, px (checked against --table when given with it)");
  auto* pp = sub->add_option("--principal-point", a->principal_point, "nominal principal point X,Y, px (default: the detector centre)");
  table->excludes(focal);
  table->excludes(pp);
  focal->needs(det);
  sub->add_option("--table-out", a->table_out, "output: the recalibrated table")->required();
  sub->add_option("--report", a->report, "output: report JSON")->required();
  sub->add_option("--score", a->score, "other observation CSV(s) to score the base and the new optics on (never fitted)");
  sub->add_option("--plots", a->plots, "folder for the plots (svg with csv beside); none without it");
  sub->add_option("--free", a->free, "parameters to fit, comma-separated: focal, principal_point, radial")->capture_default_str();
  sub->add_option("--catalog-epoch", a->catalog_epoch, "Julian epoch of the catalogue places (proper motion)")
      ->check(starcal::app::finite_in(1000.0, 3000.0))
      ->capture_default_str();
  auto* site = sub->add_option("--site", a->site, "ground session: LAT,LON,HEIGHT_M (deg, deg east, m) for refraction; needs time_utc");
  sub->add_option("--pressure-hpa", a->pressure_hpa, "air pressure at the site, hPa")
      ->check(starcal::app::finite_in(0.0, 1200.0))->needs(site)->capture_default_str();
  sub->add_option("--air-temperature-c", a->air_temperature_c, "air temperature at the site, degC")
      ->check(starcal::app::finite_in(-80.0, 60.0))->needs(site)->capture_default_str();
  sub->add_option("--relative-humidity", a->humidity, "relative humidity at the site, 0..1")
      ->check(starcal::app::finite_in(0.0, 1.0))->needs(site)->capture_default_str();
  sub->callback([a] {
    const g::RecalibrateOptions o = options_from(*a);
    {
      // Before any work: no output may be an input (nothing written otherwise).
      std::vector<g::FileRole> inputs, outputs{{a->table_out, "table"}, {a->report, "report"}};
      for (const auto& p : a->observations) inputs.push_back({p, "observations"});
      for (const auto& p : a->score) inputs.push_back({p, "scored observations"});
      if (!a->table.empty()) inputs.push_back({a->table, "base table"});
      g::check_output_paths(inputs, outputs);
    }
    const g::RecalibrationResult r = g::recalibrate(o);
    for (const auto& w : r.warnings) std::cerr << "starcal recalibrate: warning: " << w << "\n";
    write_outputs(*a, r);
    std::cout << g::recalibration_summary(r);
  });
}
