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

namespace {

/// Step 1, before anything is read: the outputs, the inputs they must not
/// be, and the scalar kind; no output may be an input or another output, or
/// exist as anything but a regular file (the plot files are checked again
/// with the rest once their names are known, still before writing).
struct FitPlan {
  bool with_report = false;
  bool with_plots = false;
  common::ScalarKind kind = common::ScalarKind::kF64;
  std::vector<std::filesystem::path> campaign_files;
  std::vector<FileRole> inputs;
  std::vector<FileRole> outputs;
};

FitPlan plan_fit(const FitCommandOptions& o) {
  if (o.table.empty()) throw std::invalid_argument("fit: --table is required");
  if (o.opencv_model != 0 && !is_opencv_model(o.opencv_model)) {
    throw std::invalid_argument("fit: --opencv-model must be 5, 8, 12 or 14, not " + std::to_string(o.opencv_model));
  }
  FitPlan p;
  // Without a report (its path empty) there are plots only when a plot
  // folder is named: the default folder is named after the report.
  p.with_report = !o.report.empty();
  p.with_plots = p.with_report || !o.plots.empty();
  p.kind = scalar_kind(o.scalar);
  p.campaign_files = o.campaigns.empty() ? std::vector<std::filesystem::path>{o.campaign} : o.campaigns;
  for (const auto& c : p.campaign_files) p.inputs.push_back({c, "campaign"});
  if (!o.validation.empty()) p.inputs.push_back({o.validation, "validation set"});
  if (!o.scurve_scan.empty()) p.inputs.push_back({o.scurve_scan, "sub-pixel scan"});
  p.outputs.push_back({o.table, "table"});
  if (p.with_report) p.outputs.push_back({o.report, "report"});
  if (!o.export_opencv.empty()) p.outputs.push_back({o.export_opencv, "OpenCV camera file"});
  check_output_paths(p.inputs, p.outputs);
  refuse_repeated_campaigns(p.campaign_files);
  return p;
}

/// The file an input is read from: itself, or what `read_from` names for it.
std::filesystem::path read_path(const FitCommandOptions& o, const std::filesystem::path& input) {
  const auto it = o.read_from.find(input);
  return it == o.read_from.end() ? input : it->second;
}

/// Step 2: the campaigns grouped into temperature plateaus, and the
/// validation set (with its temperatures).
struct FitInputs {
  std::vector<Plateau> plateaus;
  TemperatureValidation validation;
};

FitInputs read_fit_inputs(const FitCommandOptions& o, const FitPlan& p) {
  FitInputs in;
  std::vector<TemperatureRows> files;
  for (const auto& c : p.campaign_files) {
    files.push_back(read_temperature_rows(read_path(o, c), o.format));
    files.back().source = c.string();
    check_angles_in_degrees(files.back().rows, files.back().lines, files.back().source);
  }
  in.plateaus = group_plateaus(files, o.plateau_width_c);
  if (!o.validation.empty()) {
    in.validation = read_temperature_validation(read_path(o, o.validation), point_tolerance_deg(o.campaign_options),
                                                o.format, o.plateau_width_c);
  }
  if (in.plateaus.size() > 1) check_thermal_inputs(o, in.plateaus, in.validation);
  if (o.star_sigma && (o.validation.empty() || in.plateaus.size() > 1)) {
    throw std::runtime_error(p.campaign_files.front().string() +
                             ": --star-sigma needs --validation (the weights come from held-out residuals) and one "
                             "temperature plateau (not a temperature model)");
  }
  return in;
}

/// With a scan or a temperature model the table holds another alignment
/// than the paper's core fit: the OpenCV camera is then fitted under the
/// table's, once the table is known (add_opencv_under).
bool table_geometry_differs(const FitCommandOptions& o, const FitInputs& in) {
  return in.plateaus.size() > 1 || !o.scurve_scan.empty();
}

/// The OpenCV models to fit: those asked for in the fit options, else with
/// --export-opencv the one of --opencv-model or, by default, every model
/// (the file then holds choose_opencv_model()'s pick).
std::vector<int> opencv_models_wanted(const FitCommandOptions& o) {
  if (!o.fit.opencv_models.empty() || o.export_opencv.empty()) return o.fit.opencv_models;
  if (o.opencv_model != 0) return {o.opencv_model};
  return std::vector<int>(kOpenCvModels.begin(), kOpenCvModels.end());
}

/// What the report records as scurve_rejected, under the keys of `method`
/// (zone or zone_thermal) without and with the S-curve.
nlohmann::json scurve_rejected_json(const std::string& scan, const std::string& why, const std::string& method,
                                    const AxisFigures& without, const AxisFigures& with) {
  return nlohmann::json{{"scan", scan},
                        {"reason", why},
                        {method + "_x_3sigma_arcsec", without.x_3sigma_arcsec},
                        {method + "_y_3sigma_arcsec", without.y_3sigma_arcsec},
                        {method + "_scurve_x_3sigma_arcsec", with.x_3sigma_arcsec},
                        {method + "_scurve_y_3sigma_arcsec", with.y_3sigma_arcsec}};
}

/// Step 3a: the scan's S-curve, left out (and the report and stderr say
/// why) when it makes the held-out figure worse (a scan from another sensor).
void fit_scurve_step(const FitCommandOptions& o, const Campaign& campaign, const std::vector<TurntablePoint>* validation,
                     const FitOptions& fo, bool one_plateau, FitCommandResult& r, PlotFiles* scan_plots) {
  Scan scan = read_scan_csv(read_path(o, o.scurve_scan), o.campaign_options, o.format);
  scan.source = o.scurve_scan.string();
  r.scan_short_positions = short_scan_positions(scan, r.warnings);
  r.scurve = compensate_scurve(campaign, scan, validation, fo);
  if (auto why = scurve_phase_slope_rejection(r.scurve->scurve)) {  // no runtime would load it
    r.warnings.push_back(o.scurve_scan.string() + ": " + *why);
    r.scurve_rejected = nlohmann::json{{"scan", o.scurve_scan.string()},
                                       {"reason", *why},
                                       {"phase_slope_px_per_px", r.scurve->scurve.phase_slope_px_per_px}};
    r.scurve.reset();
    return;
  }
  if (one_plateau) {  // else judged on the temperature model (fit_thermal_step)
    if (auto why = scurve_rejection(r.fit, *r.scurve)) {
      r.warnings.push_back(o.scurve_scan.string() + ": " + *why);
      r.scurve_rejected = scurve_rejected_json(o.scurve_scan.string(), *why, "zone", r.fit.method("zone")->validation,
                                               r.scurve->zone_scurve.validation);
      r.scurve.reset();
    }
  }
  // The S-curve's plots need the scan, read here.
  if (scan_plots != nullptr && r.scurve) add_scurve_plots(*scan_plots, *r.scurve, scan, one_plateau);
}

/// Step 3b: the temperature model. With a scan, the S-curve (fitted on the
/// reference plateau) is kept only when it lowers the temperature model's
/// held-out figure: the model is then fitted without it too, and the one
/// without is the table otherwise (byte for byte the fit without a scan).
void fit_thermal_step(const FitCommandOptions& o, const FitInputs& in, const FitOptions& fo, FitCommandResult& r,
                      PlotFiles* scan_plots) {
  r.thermal = fit_thermal(in.plateaus, in.validation, fo, o.campaign_options, r.scurve ? &*r.scurve : nullptr);
  if (r.scurve) {
    ThermalFit plain = fit_thermal(in.plateaus, in.validation, fo, o.campaign_options, nullptr);
    const AxisFigures& without = plain.zone_thermal.validation;
    const AxisFigures& with = r.thermal->zone_thermal.validation;
    if (auto why = scurve_rejection(without, with, plain.reference_fit.validation_kind, "temperature model")) {
      r.warnings.push_back(o.scurve_scan.string() + ": " + *why);
      r.scurve_rejected = scurve_rejected_json(o.scurve_scan.string(), *why, "zone_thermal", without, with);
      r.scurve.reset();
      r.thermal = std::move(plain);
      if (scan_plots != nullptr) scan_plots->clear();  // the plots of an S-curve the table does not carry
    }
  }
  r.fit = std::move(r.thermal->reference_fit);
}

/// Step 3: the paper's fit (one plateau), the S-curve, the temperature model.
void fit_models(const FitCommandOptions& o, const FitInputs& in, const FitOptions& fo, FitCommandResult& r,
                PlotFiles* scan_plots) {
  const std::vector<Plateau>& plateaus = in.plateaus;
  // One plateau (or no temperature at all): the paper's calibration, as
  // before. Several: the scan (taken at one temperature) is fitted on the
  // reference plateau's campaign.
  const Plateau& scan_plateau = plateaus[plateaus.size() == 1 ? 0 : reference_plateau(plateaus)];
  const Campaign campaign = plateaus.size() == 1 || !o.scurve_scan.empty()
                                ? build_campaign(scan_plateau.rows, scan_plateau.lines, scan_plateau.source(),
                                                 o.campaign_options)
                                : Campaign{};
  const std::vector<TurntablePoint>* validation_points = o.validation.empty() ? nullptr : &in.validation.points;
  if (plateaus.size() == 1) r.fit = fit_calibration(campaign, validation_points, fo);
  if (!o.scurve_scan.empty()) fit_scurve_step(o, campaign, validation_points, fo, plateaus.size() == 1, r, scan_plots);
  if (plateaus.size() > 1) fit_thermal_step(o, in, fo, r, scan_plots);
}

/// The OpenCV camera file's text (empty without --export-opencv).
std::string opencv_file_text(const FitCommandOptions& o, const CalibrationFit& fit) {
  if (o.export_opencv.empty()) return "";
  const OpenCvChoice choice = choose_opencv_model(fit);
  if (choice.chosen() == nullptr) throw std::logic_error("fit: the OpenCV model was not fitted");
  return opencv_camera_yaml(choice.chosen()->model->camera());
}

std::vector<std::uint8_t> pack_fitted_table(const CalibrationModel& model, const FitCommandOptions& o,
                                            const FitPlan& p) {
  try {
    return pack_table(model, p.kind);
  } catch (const std::exception& e) {
    throw std::runtime_error(p.campaign_files.front().string() + ": the fitted model cannot be packed as " + o.scalar +
                             ": " + e.what());
  }
}

/// Names of the inputs and outputs, as the report records them.
ReportContext report_context(const FitCommandOptions& o, const FitPlan& p, const std::filesystem::path& plots_dir,
                             std::span<const std::uint8_t> table) {
  ReportContext ctx;
  for (const auto& c : p.campaign_files) ctx.campaign_path += (ctx.campaign_path.empty() ? "" : ", ") + c.string();
  ctx.validation_path = o.validation.string();
  ctx.table_path = o.table.string();
  ctx.scalar = o.scalar;
  ctx.table_bytes = table.size();
  ctx.plots_dir = plots_dir.string();
  ctx.opencv_path = o.export_opencv.string();
  ctx.command_line = o.command_line;
  ctx.table_data = table;
  const auto facts = [&](const std::filesystem::path& input) {
    InputFileFacts f = input_file_facts(read_path(o, input));
    f.path = input.string();
    return f;
  };
  for (const auto& c : p.campaign_files) ctx.inputs.push_back(facts(c));
  if (!o.validation.empty()) ctx.inputs.push_back(facts(o.validation));
  if (!o.scurve_scan.empty()) ctx.inputs.push_back(facts(o.scurve_scan));
  return ctx;
}

/// Step 4b: the report, every section of what was fitted.
nlohmann::json fit_command_report(const FitCommandOptions& o, const FitCommandResult& r, const ReportContext& ctx,
                                  const TableGeometry& geometry) {
  nlohmann::json report = fit_report_json(r.fit, ctx);
  if (r.scurve) add_scurve_report(report, *r.scurve, o.scurve_scan.string());
  if (!r.scurve_rejected.is_null()) report["scurve_rejected"] = r.scurve_rejected;
  if (!o.scurve_scan.empty()) report["scan_short_positions"] = r.scan_short_positions;
  if (r.thermal) add_thermal_report(report, *r.thermal, r.fit);
  if (r.star_sigma) report["star_sigma"] = star_sigma_json(*r.star_sigma);
  add_table_geometry(report, geometry);
  return report;
}

/// Step 4c: what stdout shows.
std::string fit_command_summary(const FitCommandResult& r, const TableGeometry& geometry) {
  std::string summary = fit_summary_text(r.fit);
  if (r.scurve) summary += scurve_summary_text(*r.scurve);
  if (!r.scurve_rejected.is_null()) summary += "S-curve left out of the table (see the report's scurve_rejected)\n";
  if (r.thermal) summary += thermal_summary_text(*r.thermal);
  summary += table_geometry_text(geometry);
  summary += opencv_summary_text(r.fit);
  return summary;
}

/// Step 5, before writing anything: every output must have a folder to go
/// into, so that a bad report path cannot leave a new table (or destroy an
/// old one); the plot folder must exist as a folder or be creatable.
void check_output_folders(const FitCommandOptions& o, const FitPlan& p, const std::filesystem::path& plots_dir) {
  for (const auto& target : p.outputs) {
    const std::filesystem::path& out = target.path;
    const std::filesystem::path parent = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
    std::error_code ec;
    if (!std::filesystem::is_directory(parent, ec)) {
      throw std::runtime_error(out.string() + ": cannot write: " + parent.string() + " is not a folder");
    }
  }
  if (p.with_plots) {
    std::error_code ec;
    const std::filesystem::path pp = plots_dir.has_parent_path() ? plots_dir.parent_path() : std::filesystem::path(".");
    if (std::filesystem::exists(plots_dir, ec) ? !std::filesystem::is_directory(plots_dir, ec)
                                               : !std::filesystem::is_directory(pp, ec)) {
      throw std::runtime_error(plots_dir.string() + ": cannot create the plot folder (report " + o.report.string() + ")");
    }
  }
}

/// Step 4: the table, report, summary and plots of what was fitted, as the
/// files to write (staging order: table, plots, OpenCV file, report).
void build_outputs(const FitCommandOptions& o, const FitPlan& p, const FitInputs& in, const FitOptions& fo,
                   FitCommandResult& r, PlotFiles& scan_plots, FitOutputFiles& files) {
  const CalibrationModel& table_model = r.thermal ? r.thermal->model : r.scurve ? r.scurve->corrected.model : r.fit.model;
  const std::vector<int> opencv_models = opencv_models_wanted(o);
  if (!opencv_models.empty() && table_geometry_differs(o, in)) add_opencv_under(r.fit, table_model, fo, opencv_models);
  if (r.thermal) r.fit.methods.push_back(r.thermal->zone_thermal);
  const std::string opencv_yaml = opencv_file_text(o, r.fit);
  if (r.scurve) r.fit.methods.push_back(r.scurve->zone_scurve);
  const TableGeometry geometry = table_geometry(r, table_model);
  r.fit.set_table_method(geometry.method);
  std::vector<std::uint8_t> table = pack_fitted_table(table_model, o, p);
  if (o.star_sigma) {
    r.star_sigma = estimate_star_sigma(table_model, table, r.fit.campaign, in.plateaus.front().rows,
                                       in.validation.points, o.validation.string());
    append_star_sigma(table, *r.star_sigma, o.table.string());
  }
  const std::filesystem::path plots_dir = o.plots.empty() ? default_plots_dir(o.report) : o.plots;
  if (p.with_plots) check_output_folder({plots_dir, "plot folder"});  // never /dev, /etc, ... nor a file
  r.report = fit_command_report(o, r, report_context(o, p, plots_dir, table), geometry);
  // Invalid UTF-8 in a file name becomes U+FFFD instead of an exception from the JSON writer.
  const std::string report_text = r.report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  auto plots = p.with_plots ? fit_plots(r.fit) : decltype(fit_plots(r.fit)){};
  plots.merge(scan_plots);
  if (p.with_plots && r.thermal) add_thermal_plots(plots, *r.thermal, r.fit);
  r.summary = fit_command_summary(r, geometry);
  check_output_folders(o, p, plots_dir);
  files.inputs = p.inputs;
  files.outputs = p.outputs;
  for (const auto& [name, svg] : plots) files.outputs.push_back({plots_dir / name, "plot"});
  files.plots_dir = p.with_plots ? plots_dir : std::filesystem::path();
  files.staged.emplace_back(o.table, std::string(table.begin(), table.end()));
  for (const auto& [name, svg] : plots) files.staged.emplace_back(plots_dir / name, svg);
  if (!o.export_opencv.empty()) files.staged.emplace_back(o.export_opencv, opencv_yaml);
  if (p.with_report) files.staged.emplace_back(o.report, report_text);
}

}  // namespace

FitCommandResult prepare_fit_command(const FitCommandOptions& o, FitOutputFiles& files) {
  const FitPlan plan = plan_fit(o);
  FitCommandResult r;
  const FitInputs in = read_fit_inputs(o, plan);
  FitOptions fo = o.fit;
  fo.opencv_models = table_geometry_differs(o, in) ? std::vector<int>{} : opencv_models_wanted(o);
  PlotFiles scan_plots;
  fit_models(o, in, fo, r, plan.with_plots ? &scan_plots : nullptr);
  build_outputs(o, plan, in, fo, r, scan_plots, files);
  return r;
}

void stage_fit_outputs(const FitOutputFiles& files, StagedOutputs& set,
                       std::vector<std::filesystem::path>& created_folders) {
  for (std::size_t k = 0; k < files.staged.size(); ++k) {
    set.stage(files.staged[k].first, std::string_view(files.staged[k].second));
    // The plot folder is created (when new) once the table is staged, before the plots.
    if (k == 0 && !files.plots_dir.empty() && !std::filesystem::exists(files.plots_dir)) {
      std::error_code ec;
      if (std::filesystem::create_directories(files.plots_dir, ec)) created_folders.push_back(files.plots_dir);
      if (ec) throw std::runtime_error(files.plots_dir.string() + ": cannot create the plot folder: " + ec.message());
    }
  }
}

FitCommandResult run_fit_command(const FitCommandOptions& o) {
  FitOutputFiles files;
  FitCommandResult r = prepare_fit_command(o, files);
  // Stage every output completely beside its target, then rename them all:
  // a failure before the renames (full disk, a folder in the way) leaves
  // every earlier file exactly as it was.
  std::vector<std::filesystem::path> created;
  try {
    StagedOutputs out(files.inputs, files.outputs);
    stage_fit_outputs(files, out, created);
    r.written = out.commit();
  } catch (...) {
    std::error_code ec;
    for (const auto& dir : created) std::filesystem::remove_all(dir, ec);
    throw;
  }
  return r;
}

}  // namespace starcal::ground
