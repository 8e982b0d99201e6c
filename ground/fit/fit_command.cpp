#include "starcal/ground/fit/fit_command.hpp"

#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "starcal/ground/fit/fit_report.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/models/opencv_camera.hpp"
#include "starcal/ground/fit/scurve_report.hpp"
#include "starcal/ground/fit/thermal_report.hpp"
#include "starcal/ground/table/table_writer.hpp"
#include "starcal/ground/table/table_report.hpp"

namespace starcal::ground {

std::filesystem::path default_plots_dir(const std::filesystem::path& report) {
  std::filesystem::path p = report;
  if (p.extension() == ".json") p.replace_extension();
  p += "-plots";
  return p;
}

namespace {

common::ScalarKind scalar_kind(const std::string& s) {
  const auto kind = parse_scalar_kind(s);
  if (!kind) throw std::invalid_argument("--scalar must be f64, f32 or fixed, not '" + s + "'");
  return *kind;
}

std::string temperatures_text(const std::vector<Plateau>& plateaus) {
  std::string s;
  for (const auto& p : plateaus) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", p.temperature_c);
    s += (s.empty() ? "" : ", ") + std::string(b);
  }
  return s + " degC";
}

/// What a temperature model needs beyond one plateau's fit.
void check_thermal_inputs(const FitCommandOptions& o, const std::vector<Plateau>& plateaus,
                          const TemperatureValidation& validation) {
  const std::string what = std::to_string(plateaus.size()) + " temperature plateaus (" + temperatures_text(plateaus) + ")";
  if (o.validation.empty()) {
    throw std::runtime_error(plateaus.front().source() + ": " + what +
                             ": a temperature model needs --validation with a temperature_c column (its figures are "
                             "taken at each validation point's own temperature)");
  }
  if (!validation.has_temperature) {
    throw std::runtime_error(o.validation.string() + ": no temperature_c column, but the campaign has " + what +
                             ": each validation point is evaluated at its own temperature");
  }
}

}  // namespace

FitCommandResult run_fit_command(const FitCommandOptions& o) {
  if (o.table.empty() || o.report.empty()) throw std::invalid_argument("fit: --table and --report are required");
  const common::ScalarKind kind = scalar_kind(o.scalar);
  // Before reading anything: no output may be an input or another output,
  // or exist as anything but a regular file (the plot files are checked
  // again with the rest once their names are known, still before writing).
  const std::vector<std::filesystem::path> campaign_files =
      o.campaigns.empty() ? std::vector<std::filesystem::path>{o.campaign} : o.campaigns;
  std::vector<FileRole> inputs;
  for (const auto& c : campaign_files) inputs.push_back({c, "campaign"});
  if (!o.validation.empty()) inputs.push_back({o.validation, "validation set"});
  if (!o.scurve_scan.empty()) inputs.push_back({o.scurve_scan, "sub-pixel scan"});
  std::vector<FileRole> outputs{{o.table, "table"}, {o.report, "report"}};
  if (!o.export_opencv.empty()) outputs.push_back({o.export_opencv, "OpenCV camera file"});
  check_output_paths(inputs, outputs);
  FitCommandResult r;
  std::vector<TemperatureRows> files;
  for (const auto& c : campaign_files) {
    files.push_back(read_temperature_rows(c, o.format));
    check_angles_in_degrees(files.back().rows, files.back().lines, files.back().source);
  }
  const std::vector<Plateau> plateaus = group_plateaus(files, o.plateau_width_c);
  FitOptions fo = o.fit;
  fo.opencv14 = fo.opencv14 || !o.export_opencv.empty();
  TemperatureValidation validation;
  if (!o.validation.empty()) validation = read_temperature_validation(o.validation, point_tolerance_deg(o.campaign_options), o.format,
                                                                          o.plateau_width_c);
  if (plateaus.size() > 1) check_thermal_inputs(o, plateaus, validation);
  // One plateau (or no temperature at all): the paper's calibration, as
  // before. Several: the scan (taken at one temperature) is fitted on the
  // reference plateau's campaign.
  const Plateau& scan_plateau = plateaus[plateaus.size() == 1 ? 0 : reference_plateau(plateaus)];
  const Campaign campaign = plateaus.size() == 1 || !o.scurve_scan.empty()
                                ? build_campaign(scan_plateau.rows, scan_plateau.lines, scan_plateau.source(),
                                                 o.campaign_options)
                                : Campaign{};
  const std::vector<TurntablePoint>* validation_points = o.validation.empty() ? nullptr : &validation.points;
  if (plateaus.size() == 1) r.fit = fit_calibration(campaign, validation_points, fo);
  if (!o.scurve_scan.empty()) {
    const Scan scan = read_scan_csv(o.scurve_scan, o.campaign_options, o.format);
    r.scurve = compensate_scurve(campaign, scan, validation_points, fo);
  }
  if (plateaus.size() > 1) {
    r.thermal = fit_thermal(plateaus, validation, fo, o.campaign_options, r.scurve ? &*r.scurve : nullptr);
    r.fit = std::move(r.thermal->reference_fit);
    r.fit.methods.push_back(r.thermal->zone_thermal);
  }
  std::string opencv_yaml;
  if (!o.export_opencv.empty()) {
    const auto* cv = dynamic_cast<const OpenCvDistortion*>(r.fit.fitted("opencv14"));
    if (cv == nullptr) throw std::logic_error("fit: the OpenCV model was not fitted");
    opencv_yaml = opencv_camera_yaml(cv->camera());
  }
  if (r.scurve) r.fit.methods.push_back(r.scurve->zone_scurve);
  std::vector<std::uint8_t> table;
  try {
    table = pack_table(r.thermal ? r.thermal->model : r.scurve ? r.scurve->corrected.model : r.fit.model, kind);
  } catch (const std::exception& e) {
    throw std::runtime_error(campaign_files.front().string() + ": the fitted model cannot be packed as " + o.scalar + ": " + e.what());
  }
  const std::filesystem::path plots_dir = o.plots.empty() ? default_plots_dir(o.report) : o.plots;
  ReportContext ctx;
  for (const auto& c : campaign_files) ctx.campaign_path += (ctx.campaign_path.empty() ? "" : ", ") + c.string();
  ctx.validation_path = o.validation.string();
  ctx.table_path = o.table.string();
  ctx.scalar = o.scalar;
  ctx.table_bytes = table.size();
  ctx.plots_dir = plots_dir.string();
  ctx.opencv_path = o.export_opencv.string();
  ctx.command_line = o.command_line;
  ctx.table_data = table;
  for (const auto& c : campaign_files) ctx.inputs.push_back(input_file_facts(c));
  if (!o.validation.empty()) ctx.inputs.push_back(input_file_facts(o.validation));
  if (!o.scurve_scan.empty()) ctx.inputs.push_back(input_file_facts(o.scurve_scan));
  r.report = fit_report_json(r.fit, ctx);
  if (r.scurve) add_scurve_report(r.report, *r.scurve, o.scurve_scan.string());
  if (r.thermal) add_thermal_report(r.report, *r.thermal, r.fit);
  // Invalid UTF-8 in a file name becomes U+FFFD instead of an exception from the JSON writer.
  const std::string report_text = r.report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  const auto plots = fit_plots(r.fit);
  r.summary = fit_summary_text(r.fit);
  if (r.scurve) r.summary += scurve_summary_text(*r.scurve);
  if (r.thermal) r.summary += thermal_summary_text(*r.thermal);
  // Before writing anything: every output must have a folder to go into, so
  // that a bad report path cannot leave a new table (or destroy an old one).
  for (const auto& target : outputs) {
    const std::filesystem::path& out = target.path;
    const std::filesystem::path parent = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
    std::error_code ec;
    if (!std::filesystem::is_directory(parent, ec)) {
      throw std::runtime_error(out.string() + ": cannot write: " + parent.string() + " is not a folder");
    }
  }
  {
    std::error_code ec;
    const std::filesystem::path pp = plots_dir.has_parent_path() ? plots_dir.parent_path() : std::filesystem::path(".");
    if (std::filesystem::exists(plots_dir, ec) ? !std::filesystem::is_directory(plots_dir, ec)
                                               : !std::filesystem::is_directory(pp, ec)) {
      throw std::runtime_error(plots_dir.string() + ": cannot create the plot folder (report " + o.report.string() + ")");
    }
  }
  // Stage every output completely beside its target, then rename them all:
  // a failure before the renames (full disk, a folder in the way) leaves
  // every earlier file exactly as it was.
  for (const auto& [name, svg] : plots) outputs.push_back({plots_dir / name, "plot"});
  bool created_dir = false;
  try {
    StagedOutputs out(inputs, outputs);
    out.stage(o.table, std::span<const std::uint8_t>(table));
    std::error_code ec;
    if (!std::filesystem::exists(plots_dir)) {
      created_dir = std::filesystem::create_directories(plots_dir, ec);
      if (ec) throw std::runtime_error(plots_dir.string() + ": cannot create the plot folder: " + ec.message());
    }
    for (const auto& [name, svg] : plots) out.stage(plots_dir / name, svg);
    if (!o.export_opencv.empty()) out.stage(o.export_opencv, opencv_yaml);
    out.stage(o.report, report_text);
    r.written = out.commit();
  } catch (...) {
    std::error_code ec;
    if (created_dir) std::filesystem::remove_all(plots_dir, ec);
    throw;
  }
  return r;
}

}  // namespace starcal::ground
