#include "starcal/ground/fit/fit_command.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "starcal/ground/fit/fit_plots.hpp"
#include "starcal/ground/fit/fit_report.hpp"
#include "starcal/ground/fit/opencv_choice.hpp"
#include "starcal/ground/core/residual_field.hpp"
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

/// OpenCV's camera fitted to the measured centroids of the paper's fit under
/// the table's alignment and focal length (not the core fit's), so that the
/// camera file and the report's alignment_rad give the table's directions;
/// evaluated as the other models (validation set or cross-validation).
void add_opencv_under(CalibrationFit& fit, const CalibrationModel& table, const FitOptions& fo,
                      const std::vector<int>& models) {
  const ResidualField field = compute_residual_field(fit.campaign, table.intrinsics, table.alignment);
  for (int n : models) {
    const OpenCvFitter fitter(fo.detector_width_px, fo.detector_height_px, n);
    const bool has_set = fit.validation_kind == "validation_set";
    FittedMethod m = fit_method(fitter, field, fit.train_points, has_set ? &fit.validation_points : nullptr, fo.progress);
    m.result.description += "; under the table's alignment and focal length, on the measured centroids";
    fit.models.push_back(std::move(m.model));
    fit.methods.push_back(std::move(m.result));
  }
}

/// Which geometry the written table carries, and where it came from.
TableGeometry table_geometry(const FitCommandResult& r, const CalibrationModel& table_model) {
  TableGeometry g;
  if (!r.thermal && !r.scurve) {
    g.method = "zone";
    return g;
  }
  g.model = &table_model;
  g.method = r.thermal ? "zone_thermal" : "zone_scurve";
  g.core = r.scurve ? &r.scurve->corrected.interior : &r.fit.interior;
  g.pre_correction_note =
      std::string("the paper's core fit on the measured centroids") + (r.thermal ? " of the reference plateau" : "") +
      ", before " + (r.scurve ? "the S-curve is removed" : "the temperature model") +
      ": what methods.zone, mesh, core and the plots are evaluated with; the written table's are the report's intrinsics and alignment_rad";
  return g;
}

}  // namespace

namespace {

/// A campaign file given twice (by the same or another spelling, or a link)
/// would count every frame twice, or, with temperatures, make a plateau of
/// the same frames twice: refused by device and inode before reading.
void refuse_repeated_campaigns(const std::vector<std::filesystem::path>& files) {
  for (std::size_t i = 0; i < files.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      std::error_code ec;
      if (std::filesystem::equivalent(files[i], files[j], ec) && !ec) {
        throw std::runtime_error(files[i].string() + ": this campaign file is given twice (the same file as " +
                                 files[j].string() + "); nothing written");
      }
    }
  }
}

/// Scan positions with fewer frames in the file than the most of their site
/// (a dropped frame): still fitted (two frames are enough for the robust
/// mean), but reported, with a warning naming the first of them.
nlohmann::json short_scan_positions(const Scan& scan, std::vector<std::string>& warnings) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& site : scan.sites) {
    int most = 0;
    for (const auto& p : site.points) most = std::max(most, p.frames);
    for (const auto& p : site.points) {
      if (p.frames < most) out.push_back({{"line", p.line}, {"frames", p.frames}, {"site_frames", most}});
    }
  }
  if (!out.empty()) {
    warnings.push_back(scan.source + ":" + std::to_string(out[0]["line"].get<std::size_t>()) + ": " +
                       std::to_string(out.size()) + " scan position(s) with fewer frames than the others of their site (" +
                       std::to_string(out[0]["frames"].get<int>()) + " instead of " +
                       std::to_string(out[0]["site_frames"].get<int>()) +
                       " here): a dropped frame? see the report's scan_short_positions");
  }
  return out;
}

}  // namespace

FitCommandResult run_fit_command(const FitCommandOptions& o) {
  if (o.table.empty()) throw std::invalid_argument("fit: --table is required");
  if (o.opencv_model != 0 && !is_opencv_model(o.opencv_model)) {
    throw std::invalid_argument("fit: --opencv-model must be 5, 8, 12 or 14, not " + std::to_string(o.opencv_model));
  }
  // Without a report (its path empty) there are plots only when a plot
  // folder is named: the default folder is named after the report.
  const bool with_report = !o.report.empty();
  const bool with_plots = with_report || !o.plots.empty();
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
  std::vector<FileRole> outputs{{o.table, "table"}};
  if (with_report) outputs.push_back({o.report, "report"});
  if (!o.export_opencv.empty()) outputs.push_back({o.export_opencv, "OpenCV camera file"});
  check_output_paths(inputs, outputs);
  refuse_repeated_campaigns(campaign_files);
  FitCommandResult r;
  std::vector<TemperatureRows> files;
  for (const auto& c : campaign_files) {
    files.push_back(read_temperature_rows(c, o.format));
    check_angles_in_degrees(files.back().rows, files.back().lines, files.back().source);
  }
  const std::vector<Plateau> plateaus = group_plateaus(files, o.plateau_width_c);
  FitOptions fo = o.fit;
  // With a scan or a temperature model the table holds another alignment
  // than the paper's core fit: the OpenCV camera is then fitted under the
  // table's, once the table is known.
  const bool table_geometry_differs = plateaus.size() > 1 || !o.scurve_scan.empty();
  if (!o.export_opencv.empty() && fo.opencv_models.empty()) {
    fo.opencv_models = o.opencv_model == 0 ? std::vector<int>(kOpenCvModels.begin(), kOpenCvModels.end())
                                           : std::vector<int>{o.opencv_model};
  }
  const std::vector<int> opencv_models = fo.opencv_models;
  const bool want_opencv = !opencv_models.empty();
  if (table_geometry_differs) fo.opencv_models.clear();
  TemperatureValidation validation;
  if (!o.validation.empty()) validation = read_temperature_validation(o.validation, point_tolerance_deg(o.campaign_options), o.format,
                                                                          o.plateau_width_c);
  if (plateaus.size() > 1) check_thermal_inputs(o, plateaus, validation);
  if (o.star_sigma && (o.validation.empty() || plateaus.size() > 1)) {
    throw std::runtime_error(campaign_files.front().string() +
                             ": --star-sigma needs --validation (the weights come from held-out residuals) and one "
                             "temperature plateau (not a temperature model)");
  }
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
  PlotFiles scan_plots;  // the S-curve's plots need the scan, read below
  if (!o.scurve_scan.empty()) {
    const Scan scan = read_scan_csv(o.scurve_scan, o.campaign_options, o.format);
    r.scan_short_positions = short_scan_positions(scan, r.warnings);
    r.scurve = compensate_scurve(campaign, scan, validation_points, fo);
    // An S-curve that makes the held-out figure worse (a scan from another
    // sensor) is left out of the table, and the report and stderr say why.
    if (plateaus.size() == 1) {
      if (auto why = scurve_rejection(r.fit, *r.scurve)) {
        r.warnings.push_back(o.scurve_scan.string() + ": " + *why);
        const AxisFigures& with = r.scurve->zone_scurve.validation;
        const AxisFigures& without = r.fit.method("zone")->validation;
        r.scurve_rejected = nlohmann::json{{"scan", o.scurve_scan.string()},
                                           {"reason", *why},
                                           {"zone_x_3sigma_arcsec", without.x_3sigma_arcsec},
                                           {"zone_y_3sigma_arcsec", without.y_3sigma_arcsec},
                                           {"zone_scurve_x_3sigma_arcsec", with.x_3sigma_arcsec},
                                           {"zone_scurve_y_3sigma_arcsec", with.y_3sigma_arcsec}};
        r.scurve.reset();
      }
    }
    if (with_plots && r.scurve) add_scurve_plots(scan_plots, *r.scurve, scan, plateaus.size() == 1);
  }
  if (plateaus.size() > 1) {
    r.thermal = fit_thermal(plateaus, validation, fo, o.campaign_options, r.scurve ? &*r.scurve : nullptr);
    r.fit = std::move(r.thermal->reference_fit);
  }
  const CalibrationModel& table_model = r.thermal ? r.thermal->model : r.scurve ? r.scurve->corrected.model : r.fit.model;
  if (want_opencv && table_geometry_differs) add_opencv_under(r.fit, table_model, fo, opencv_models);
  if (r.thermal) r.fit.methods.push_back(r.thermal->zone_thermal);
  std::string opencv_yaml;
  if (!o.export_opencv.empty()) {
    const OpenCvChoice choice = choose_opencv_model(r.fit);
    if (choice.chosen() == nullptr) throw std::logic_error("fit: the OpenCV model was not fitted");
    opencv_yaml = opencv_camera_yaml(choice.chosen()->model->camera());
  }
  if (r.scurve) r.fit.methods.push_back(r.scurve->zone_scurve);
  const TableGeometry geometry = table_geometry(r, table_model);
  r.fit.set_table_method(geometry.method);
  std::vector<std::uint8_t> table;
  try {
    table = pack_table(table_model, kind);
  } catch (const std::exception& e) {
    throw std::runtime_error(campaign_files.front().string() + ": the fitted model cannot be packed as " + o.scalar + ": " + e.what());
  }
  if (o.star_sigma) {
    r.star_sigma = estimate_star_sigma(table_model, table, campaign, scan_plateau.rows, validation.points,
                                       o.validation.string());
    append_star_sigma(table, *r.star_sigma, o.table.string());
  }
  const std::filesystem::path plots_dir = o.plots.empty() ? default_plots_dir(o.report) : o.plots;
  if (with_plots) check_output_folder({plots_dir, "plot folder"});  // never /dev, /etc, ... nor a file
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
  if (!r.scurve_rejected.is_null()) r.report["scurve_rejected"] = r.scurve_rejected;
  if (!o.scurve_scan.empty()) r.report["scan_short_positions"] = r.scan_short_positions;
  if (r.thermal) add_thermal_report(r.report, *r.thermal, r.fit);
  if (r.star_sigma) r.report["star_sigma"] = star_sigma_json(*r.star_sigma);
  add_table_geometry(r.report, geometry);
  // Invalid UTF-8 in a file name becomes U+FFFD instead of an exception from the JSON writer.
  const std::string report_text = r.report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  auto plots = with_plots ? fit_plots(r.fit) : decltype(fit_plots(r.fit)){};
  plots.merge(scan_plots);
  if (with_plots && r.thermal) add_thermal_plots(plots, *r.thermal, r.fit);
  r.summary = fit_summary_text(r.fit);
  if (r.scurve) r.summary += scurve_summary_text(*r.scurve);
  if (!r.scurve_rejected.is_null()) r.summary += "S-curve left out of the table (see the report's scurve_rejected)\n";
  if (r.thermal) r.summary += thermal_summary_text(*r.thermal);
  r.summary += table_geometry_text(geometry);
  r.summary += opencv_summary_text(r.fit);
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
  if (with_plots) {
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
    if (with_plots && !std::filesystem::exists(plots_dir)) {
      created_dir = std::filesystem::create_directories(plots_dir, ec);
      if (ec) throw std::runtime_error(plots_dir.string() + ": cannot create the plot folder: " + ec.message());
    }
    for (const auto& [name, svg] : plots) out.stage(plots_dir / name, svg);
    if (!o.export_opencv.empty()) out.stage(o.export_opencv, opencv_yaml);
    if (with_report) out.stage(o.report, report_text);
    r.written = out.commit();
  } catch (...) {
    std::error_code ec;
    if (created_dir) std::filesystem::remove_all(plots_dir, ec);
    throw;
  }
  return r;
}

}  // namespace starcal::ground
