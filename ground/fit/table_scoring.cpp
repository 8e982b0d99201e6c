#include "starcal/ground/fit/table_scoring.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "starcal/common/status.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/fit/fit_report.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/io/input_file.hpp"
#include "starcal/ground/io/svg_plot.hpp"
#include "starcal/ground/table/report_trace.hpp"
#include "starcal/ground/table/table_report.hpp"
#include "starcal/ground/table/table_vectors.hpp"

namespace starcal::ground {

Alignment alignment_of(const Eigen::Matrix3d& a) {
  // Row 3 of Rz·Ry·Rx is (sin φ2, −cos φ2 sin φ1, cos φ2 cos φ1); column 1 is
  // cos φ2 (cos φ3, −sin φ3, ·).
  Alignment al;
  al.phi2 = std::asin(std::clamp(a(2, 0), -1.0, 1.0));
  al.phi1 = std::atan2(-a(2, 1), a(2, 2));
  al.phi3 = std::atan2(-a(1, 0), a(0, 0));
  return al;
}

namespace {

/// The alignment_rad of the table's fit report, after checking that the
/// report is of this table (table.bytes and table.crc32, as `inspect --report`).
Alignment alignment_from_report(const std::filesystem::path& path, const nlohmann::json& table_facts) {
  const std::string text = read_input_file(path, {std::size_t{1} << 30, 0, "report", "a fit report is far smaller"});
  nlohmann::json rep;
  try {
    rep = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": not a JSON report: " + e.what());
  }
  const auto number = [&](const char* section, const char* key) {
    if (!rep.is_object() || !rep.contains(section) || !rep[section].is_object() || !rep[section].contains(key) ||
        !rep[section][key].is_number()) {
      throw std::runtime_error(path.string() + ": the report has no " + section + "." + key + " (not a fit report)");
    }
    return rep[section][key].get<double>();
  };
  const double bytes = number("table", "bytes");
  const bool crc_ok = rep["table"].contains("crc32") && rep["table"]["crc32"].is_string() &&
                      rep["table"]["crc32"].get<std::string>() == table_facts.value("crc32", std::string());
  if (!crc_ok || bytes != table_facts.value("bytes", 0.0)) {
    throw std::runtime_error(path.string() + ": this report is not of the table " + table_facts.value("path", std::string()) +
                             " (its table.bytes or table.crc32 differ): its alignment belongs to another table");
  }
  return {number("alignment_rad", "phi1"), number("alignment_rad", "phi2"), number("alignment_rad", "phi3")};
}

struct Scored {
  std::vector<Eigen::Vector3d> computed;  ///< the table's star vector per point
  std::vector<Eigen::Vector3d> turntable;  ///< the turntable direction per point
  std::size_t extrapolated = 0;
};

/// Every validation point through the runtime (at its own temperature when
/// the table has a temperature model); a point the runtime flags off the
/// detector or not finite is refused, naming its line.
Scored score_points(const TableVectors& t, const TemperatureValidation& v, const std::filesystem::path& file) {
  Scored s;
  for (std::size_t k = 0; k < v.points.size(); ++k) {
    const TurntablePoint& p = v.points[k];
    const TableVectors::Star star =
        t.has_temperature_model() ? t.star(p.x_px, p.y_px, v.temperature_c[k]) : t.star(p.x_px, p.y_px);
    if ((star.status & (common::kStarOffDetector | common::kStarNonFinite | common::kStarNumericalFault)) != 0) {
      throw std::runtime_error(file.string() + ":" + std::to_string(p.line) + ": the centroid (" + std::to_string(p.x_px) +
                               ", " + std::to_string(p.y_px) + ") is off the table's detector or gives no star vector");
    }
    if ((star.status & common::kStarExtrapolated) != 0) ++s.extrapolated;
    s.computed.push_back(star.v);
    s.turntable.push_back(turntable_direction(p.azimuth_deg * kDegToRad, p.elevation_deg * kDegToRad));
  }
  return s;
}

std::string table_method(const TableVectors& t) {
  return t.has_temperature_model() ? "zone_thermal" : t.has_scurve() ? "zone_scurve" : "zone";
}

nlohmann::json alignment_json(const EvaluateOptions& o, const EvaluateResult& r) {
  nlohmann::json j = {{"alignment_rad", {{"phi1", r.alignment.phi1}, {"phi2", r.alignment.phi2}, {"phi3", r.alignment.phi3}}}};
  if (r.alignment_solved) {
    j["source"] = "best_rotation";
    j["note"] =
        "the table holds no turntable-to-sensor alignment: solved as the rotation that best maps the validation "
        "points' turntable directions onto the table's star vectors (3 parameters fitted on the points scored, so "
        "the figures are slightly optimistic); give --fit-report for the fit's own alignment";
  } else {
    j["source"] = "fit_report";
    j["fit_report"] = o.fit_report.string();
  }
  return j;
}

nlohmann::json evaluate_report(const EvaluateOptions& o, const EvaluateResult& r, const nlohmann::json& table_facts,
                               std::size_t points) {
  nlohmann::json j;
  j["schema_version"] = kReportSchemaVersion;
  j["starcal_version"] = std::string(starcal_version());
  j["generator"] = "starcal evaluate " + std::string(starcal_version());
  j["command_line"] = o.command_line;
  j["created_utc"] = utc_now_iso8601();
  nlohmann::json inputs = nlohmann::json::array();
  inputs.push_back(to_json(input_file_facts(o.validation)));
  if (!o.fit_report.empty()) inputs.push_back(to_json(input_file_facts(o.fit_report)));
  j["inputs"] = inputs;
  j["table"] = table_facts;
  j["table"]["method"] = r.method;
  j["alignment"] = alignment_json(o, r);
  j["validation"] = validation_section_json("validation_set", points, r.extrapolated, o.validation.string());
  j["methods"][r.method] = {{"description", "the table through the flight runtime (double)"},
                            {"validation", method_validation_json(r.figures, "validation_set")}};
  return j;
}

std::string evaluate_summary(const EvaluateOptions& o, const EvaluateResult& r, std::size_t points) {
  char b[512];
  std::string s;
  std::snprintf(b, sizeof b, "table %s (%s) on %s: %zu points, %zu outside the mesh\n", o.table.string().c_str(),
                r.method.c_str(), o.validation.string().c_str(), points, r.extrapolated);
  s += b;
  std::snprintf(b, sizeof b, "alignment %s: phi = (%.6f, %.6f, %.6f) rad\n",
                r.alignment_solved ? "solved on these points (best rotation; the table holds none)" : "from the fit report",
                r.alignment.phi1, r.alignment.phi2, r.alignment.phi3);
  s += b;
  if (r.figures.has_3sigma()) {
    std::snprintf(b, sizeof b, "validation 3 sigma x / y: %.2f / %.2f arcsec (max %.2f / %.2f)\n", r.figures.x_3sigma_arcsec,
                  r.figures.y_3sigma_arcsec, r.figures.x_max_arcsec, r.figures.y_max_arcsec);
  } else {
    std::snprintf(b, sizeof b, "validation: fewer than %zu points, so no 3 sigma figure (max %.2f / %.2f arcsec)\n",
                  kMinPointsFor3Sigma, r.figures.x_max_arcsec, r.figures.y_max_arcsec);
  }
  return s + b;
}

std::string csv_number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

/// The errors at the points as arrows on the detector (ΔLy along x, ΔLx
/// along y, 1 arcsec drawn as 5 px), and the same as CSV.
std::map<std::string, std::string> evaluate_plots(const EvaluateResult& r, const TemperatureValidation& v,
                                                  const std::vector<Eigen::Vector2d>& errors, int width, int height) {
  SvgPlot p(760, 800, "residual error of the table (" + r.method + ") on the validation points");
  const double scale = 5.0 * kArcsecPerRad;  // px per radian
  char b[200];
  std::snprintf(b, sizeof b, "3 sigma x/y %.2f / %.2f\" (max %.2f / %.2f); arrows = error, 1 arcsec = 5 px",
                r.figures.x_3sigma_arcsec, r.figures.y_3sigma_arcsec, r.figures.x_max_arcsec, r.figures.y_max_arcsec);
  p.note(b);
  p.set_axes(-0.5, width - 0.5, -0.5, height - 0.5, "x (px)", "y (px, down)", true);
  std::string csv = "azimuth_deg,elevation_deg,x_px,y_px,error_x_arcsec,error_y_arcsec\n";
  for (std::size_t k = 0; k < errors.size(); ++k) {
    const TurntablePoint& q = v.points[k];
    p.arrow(q.x_px, q.y_px, -errors[k].y() * scale, -errors[k].x() * scale, "#1f5fbf");
    csv += csv_number(q.azimuth_deg) + "," + csv_number(q.elevation_deg) + "," + csv_number(q.x_px) + "," +
           csv_number(q.y_px) + "," + csv_number(errors[k].x() * kArcsecPerRad) + "," +
           csv_number(errors[k].y() * kArcsecPerRad) + "\n";
  }
  p.legend("validation point error", "#1f5fbf");
  return {{"evaluate-residuals.svg", p.str()}, {"evaluate-residuals.csv", csv}};
}

}  // namespace

std::vector<std::filesystem::path> write_report_and_plots(std::span<const FileRole> inputs,
                                                          const std::filesystem::path& report,
                                                          const std::string& report_text,
                                                          const std::filesystem::path& plots,
                                                          const std::map<std::string, std::string>& plot_files) {
  std::vector<FileRole> outputs;
  if (!report.empty()) outputs.push_back({report, "report"});
  if (!plots.empty()) {
    check_output_folder({plots, "plot folder"});
    for (const auto& [name, text] : plot_files) outputs.push_back({plots / name, "plot"});
  }
  if (outputs.empty()) return {};
  bool created = false;
  try {
    StagedOutputs out(inputs, outputs);
    if (!report.empty()) out.stage(report, report_text);
    if (!plots.empty()) {
      std::error_code ec;
      if (!std::filesystem::exists(plots)) created = std::filesystem::create_directories(plots, ec);
      if (ec) throw std::runtime_error(plots.string() + ": cannot create the plot folder: " + ec.message());
      for (const auto& [name, text] : plot_files) out.stage(plots / name, text);
    }
    return out.commit();
  } catch (...) {
    std::error_code ec;
    if (created) std::filesystem::remove_all(plots, ec);
    throw;
  }
}

EvaluateResult run_evaluate_command(const EvaluateOptions& o) {
  if (o.table.empty()) throw std::invalid_argument("evaluate: --table is required");
  std::vector<FileRole> inputs{{o.table, "table"}, {o.validation, "validation set"}};
  if (!o.fit_report.empty()) inputs.push_back({o.fit_report, "fit report"});
  std::vector<FileRole> outputs;
  if (!o.report.empty()) outputs.push_back({o.report, "report"});
  check_output_paths(inputs, outputs);
  if (!o.plots.empty()) check_output_folder({o.plots, "plot folder"});
  const std::vector<std::uint8_t> bytes = read_table_file(o.table);
  const TableVectors table(bytes, o.table.string());
  const nlohmann::json facts = table_facts_json(o.table.string(), bytes);
  const TemperatureValidation v =
      read_temperature_validation(o.validation, point_tolerance_deg(o.campaign_options), o.format, o.plateau_width_c);
  if (table.has_temperature_model() && !v.has_temperature) {
    throw std::runtime_error(o.validation.string() + ": no temperature_c column, but " + o.table.string() +
                             " has a temperature model: each point is scored at its own temperature");
  }
  EvaluateResult r;
  r.method = table_method(table);
  const Scored s = score_points(table, v, o.validation);
  r.extrapolated = s.extrapolated;
  r.alignment_solved = o.fit_report.empty();
  r.alignment = r.alignment_solved ? alignment_of(best_rotation(s.turntable, s.computed)) : alignment_from_report(o.fit_report, facts);
  std::vector<Eigen::Vector2d> errors;
  for (std::size_t k = 0; k < v.points.size(); ++k) {
    errors.push_back(angle_error(reference_vector(r.alignment, v.points[k].azimuth_deg, v.points[k].elevation_deg), s.computed[k]));
  }
  r.figures = three_sigma(errors);
  r.report = evaluate_report(o, r, facts, v.points.size());
  r.summary = evaluate_summary(o, r, v.points.size());
  const auto plots = o.plots.empty() ? std::map<std::string, std::string>{}
                                     : evaluate_plots(r, v, errors, table.detector_width(), table.detector_height());
  r.written = write_report_and_plots(inputs, o.report,
                                     r.report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n", o.plots,
                                     plots);
  return r;
}

}  // namespace starcal::ground
